# shellcheck shell=bash disable=SC2034  # sets globals for the script that sources it
# Sourced by compare.sh, render.sh and bake.sh: their shared options, read from the front of
# the command line, checked, and removed from it (and by submit.sh for the checks).
#   parse_array_options USAGE "$@"; set -- "${rest[@]}"
# Sets: tasks (--tasks N, default 4), resubmit (--resubmit-failed: 1), relief (--relief PATH,
# default this tree's build), and submit_opts: what goes on to submit.sh (--cpus-per-task C,
# --time T, --partition P, --account A, --throttle K, --no-wait). USAGE (the positional
# arguments) is printed with the options when fewer than `need` arguments remain.
parse_array_options() {
  local usage=$1 need=$2
  shift 2
  tasks=4 resubmit=0 submit_opts=()
  relief="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/build/tools/relief"
  local cpus=1 throttle=""
  while [ $# -gt 0 ]; do
    case "$1" in
      --tasks) tasks=$2; shift 2 ;;
      --cpus-per-task) cpus=$2; submit_opts+=("$1" "$2"); shift 2 ;;
      --throttle) throttle=$2; submit_opts+=("$1" "$2"); shift 2 ;;
      --time|--partition|--account) submit_opts+=("$1" "$2"); shift 2 ;;
      --no-wait) submit_opts+=("$1"); shift ;;
      --resubmit-failed) resubmit=1; shift ;;
      --relief) relief=$2; shift 2 ;;
      *) break ;;
    esac
  done
  if [ $# -lt "$need" ]; then
    echo "usage: $0 [--tasks N] [--cpus-per-task C] [--time T] [--partition P] [--account A]" \
      "[--throttle K] [--no-wait] [--resubmit-failed] [--relief PATH] $usage" >&2
    exit 2
  fi
  check_array_options "$tasks" "$cpus" "$throttle"
  relief=$(realpath "$relief")
  rest=("$@")
}

# check_array_options TASKS CPUS THROTTLE: exit 2 unless each is a positive number (THROTTLE
# may be empty) and sbatch is installed. submit.sh checks its own options with it too.
check_array_options() {
  local pair
  for pair in "tasks:$1" "cpus-per-task:$2" ${3:+"throttle:$3"}; do
    if ! [[ "${pair#*:}" =~ ^[1-9][0-9]*$ ]]; then
      echo "$0: --${pair%%:*} ${pair#*:}: expected a positive number" >&2
      exit 2
    fi
  done
  if ! command -v sbatch >/dev/null 2>&1; then
    echo "$0: sbatch not found (install slurm-client, or run relief directly)" >&2
    exit 2
  fi
}
