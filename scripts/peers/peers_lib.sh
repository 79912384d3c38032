# scripts/peers/peers_lib.sh: what the peer comparison scripts share; sourced, not run. A
# script's skip is exit 77 (ctest's SKIP_RETURN_CODE), a missing tool exit 2.

# peers_require_asset SCRIPT PATH WHAT: skip unless the shared asset PATH exists.
peers_require_asset() {
  [ -e "$2" ] || { echo "$1: skipped: needs $2 ($3)" >&2; exit 77; }
}

# peers_require_blender SCRIPT: skip unless Blender is installed.
peers_require_blender() {
  command -v blender >/dev/null ||
    { echo "$1: skipped: blender is not installed (apt-get install blender)" >&2; exit 77; }
}

# peers_require_tools SCRIPT TOOL...: exit 2 naming the first tool that is missing.
peers_require_tools() {
  local script=$1 tool
  shift
  for tool in "$@"; do
    command -v "$tool" >/dev/null || { echo "$script: needs $tool" >&2; exit 2; }
  done
}

# relmse TEST REFERENCE: relMSE of TEST's beauty against REFERENCE's, as `relief diff` ($relief)
# measures it.
relmse() {
  "$relief" diff "$1" "$2" --layers beauty --json | sed -n 's/.*"relmse": \([0-9.e+-]*\).*/\1/p'
}
