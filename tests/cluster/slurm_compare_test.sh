#!/usr/bin/env bash
# A comparison run as a Slurm job array on a throw-away two-node cluster on this machine gives
# exactly the metrics of the same comparison run in one process: the units are independent
# and the merge is the same code. The submission returns at once (--no-wait) and the merge
# job runs by itself after the array; each task renders with its --cpus-per-task threads; a
# failing task cancels the merge and makes the waiting script exit 3. Exit 77 (ctest:
# skipped) only when Slurm is not installed.
#   tests/cluster/slurm_compare_test.sh SOURCE_DIR RELIEF_BINARY
set -euo pipefail
src=$1
relief=$2
for tool in mungekey munged slurmctld slurmd sbatch sinfo; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: $tool not found (scripts/install-deps.sh installs slurmctld slurmd slurm-client munge)"
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: the throw-away cluster runs its daemons as root"
  exit 77
fi

run=$(mktemp -d -t relief-slurm-test.XXXXXX)
chmod 0755 "$run"
cleanup() {
  "$src/scripts/slurm/local-cluster.sh" stop "$run/cluster" || true
  rm -rf "$run"
}
trap cleanup EXIT

"$src/scripts/slurm/local-cluster.sh" start "$run/cluster" 2 2
export SLURM_CONF="$run/cluster/slurm.conf"

scene="$src/scenes/compare/brick_plane.json"
opts=(--modes normal,pom --elevations 45,10 --size 64x64 --spp 2)
"$src/scripts/slurm/compare.sh" --tasks 3 --cpus-per-task 2 --no-wait --relief "$relief" \
  "$scene" "$run/slurm" "${opts[@]}" > "$run/slurm.out" 2>&1 || { cat "$run/slurm.out"; exit 1; }
# The script has returned: the array and the merge run without it.
"$relief" compare "$scene" -o "$run/local" "${opts[@]}" -q
for _ in $(seq 240); do
  grep -qs "relief-exit:" "$run"/slurm/slurm-merge-*.log && break
  sleep 1
done
cat "$run"/slurm/slurm-merge-*.log >> "$run/slurm.out" 2>/dev/null || true
grep -q "relief-exit: 0" "$run/slurm.out" || { echo "FAIL: the merge job did not finish"; cat "$run/slurm.out"; exit 1; }
threads=$(cat "$run"/slurm/slurm-*_*.log | grep -c "with 2 threads" || true)
if [ "$threads" -ne 3 ]; then
  echo "FAIL: expected 3 tasks with 2 threads (--cpus-per-task 2), found $threads"
  cat "$run"/slurm/slurm-*_*.log
  exit 1
fi

# Every task ran on the cluster and rendered its share: 3 renders x 2 cameras + 2 checks = 8.
logs=$(ls "$run"/slurm/slurm-*_*.log | wc -l)
if [ "$logs" -ne 3 ]; then
  echo "FAIL: expected 3 task logs, found $logs"
  exit 1
fi
rendered=$(cat "$run"/slurm/slurm-*_*.log | grep -o 'rendered [0-9]*' | awk '{s += $2} END {print s}')
if [ "$rendered" -ne 8 ]; then
  echo "FAIL: the tasks rendered $rendered units, expected 8"
  cat "$run"/slurm/slurm-*_*.log
  exit 1
fi
grep -q "report: " "$run/slurm.out" || { echo "FAIL: the merge wrote no report"; cat "$run/slurm.out"; exit 1; }

python3 - "$run/slurm/metrics.json" "$run/local/metrics.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
rows = lambda j: [r for r in j["rows"] if r["metric"] not in ("render_seconds", "build_seconds")]
if rows(a) != rows(b):
    diff = [(x, y) for x, y in zip(rows(a), rows(b)) if x != y][:5]
    sys.exit("FAIL: the cluster's metrics differ from the in-process run: %s" % diff)
print("OK: %d metric rows identical; %s" % (len(rows(a)), a["reference_check"]["summary"]))
PY

# A lost unit (as a cancelled task leaves it): --resubmit-failed runs only the shard that owns
# it (pom at 10 degrees is work item 5: task 5 % 3 = 2), then the merge, and the metrics are
# the same again.
rm "$run/slurm/renders/pom/e10_a0.exr"
"$src/scripts/slurm/compare.sh" --tasks 3 --resubmit-failed --relief "$relief" "$scene" \
  "$run/slurm" "${opts[@]}" > "$run/resubmit.out" 2>&1 || { cat "$run/resubmit.out"; exit 1; }
grep -q "resubmitting tasks 2 of 3" "$run/resubmit.out" || {
  echo "FAIL: expected only task 2 to be resubmitted"
  cat "$run/resubmit.out"
  exit 1
}
python3 - "$run/slurm/metrics.json" "$run/local/metrics.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
rows = lambda j: [r for r in j["rows"] if r["metric"] not in ("render_seconds", "build_seconds")]
if rows(a) != rows(b):
    sys.exit("FAIL: after --resubmit-failed the metrics differ from the in-process run")
print("OK: --resubmit-failed ran one task; %d metric rows identical again" % len(rows(a)))
PY

# A task that fails (here: a "relief" that always exits 1) cancels the merge, and the waiting
# script says so with exit 3, not 1 (a failed threshold) or 0.
rc=0
"$src/scripts/slurm/compare.sh" --tasks 2 --relief /bin/false "$scene" "$run/failing" "${opts[@]}" \
  > "$run/failing.out" 2>&1 || rc=$?
if [ "$rc" -ne 3 ] || ! grep -q "merge did not run" "$run/failing.out"; then
  echo "FAIL: a failed task gave exit $rc (expected 3)"
  cat "$run/failing.out"
  exit 1
fi
echo "OK: a failed task exits 3"
