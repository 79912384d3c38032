#!/usr/bin/env bash
# A comparison run as a Slurm job array on a throw-away two-node cluster on this machine gives
# exactly the metrics of the same comparison run in one process: the units are independent
# and the merge is the same code. The submission returns at once (--no-wait) and the merge
# job runs by itself after the array; each task renders with its --cpus-per-task threads; a
# failing task cancels the merge and makes the waiting script exit 3; a cancelled task is
# finished by --resubmit-failed alone. An image rendered in
# bands (render.sh) and a bake in bands (bake.sh) merge to one process's. Exit 77 (ctest:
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

# Fails unless the comparison metrics in $1 are those of the in-process run in $2 (every row
# but the timings); $3 says which run it was.
same_metrics() {
  python3 - "$1" "$2" "$3" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
rows = lambda j: [r for r in j["rows"] if r["metric"] not in ("render_seconds", "build_seconds")]
if rows(a) != rows(b):
    diff = [(x, y) for x, y in zip(rows(a), rows(b)) if x != y][:5]
    sys.exit("FAIL: %s: the metrics differ from the in-process run: %s" % (sys.argv[3], diff))
print("OK: %s: %d metric rows identical; %s" % (sys.argv[3], len(rows(a)),
                                              a["reference_check"]["summary"]))
PY
}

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

same_metrics "$run/slurm/metrics.json" "$run/local/metrics.json" "the job array"

# A lost unit (as a cancelled task leaves it): --resubmit-failed runs only the shard that owns
# it (the cost-balanced assignment's: `relief compare --missing-shards` names it), then the
# merge, and the metrics are the same again.
rm "$run/slurm/renders/pom/e10_a0.exr"
owner=$("$relief" compare "$scene" -o "$run/slurm" "${opts[@]}" -q --missing-shards 3)
[[ "$owner" =~ ^[0-2]$ ]] || { echo "FAIL: expected one shard to own the lost unit, got '$owner'"; exit 1; }
"$src/scripts/slurm/compare.sh" --tasks 3 --resubmit-failed --relief "$relief" "$scene" \
  "$run/slurm" "${opts[@]}" > "$run/resubmit.out" 2>&1 || { cat "$run/resubmit.out"; exit 1; }
grep -q "resubmitting tasks $owner of 3" "$run/resubmit.out" || {
  echo "FAIL: expected only task $owner to be resubmitted"
  cat "$run/resubmit.out"
  exit 1
}
same_metrics "$run/slurm/metrics.json" "$run/local/metrics.json" \
  "--resubmit-failed after a lost unit (one task)"

# A cancelled task (scancel, as an operator or a preemption does it): with --throttle 1 the
# tasks run one at a time, so task 2 is still pending when it is cancelled. The merge's
# dependency can then never be met and Slurm cancels the merge too; --resubmit-failed alone
# finishes the comparison, with the metrics of one process.
"$src/scripts/slurm/compare.sh" --tasks 3 --throttle 1 --no-wait --relief "$relief" "$scene" \
  "$run/cancel" "${opts[@]}" > "$run/cancel.out" 2>&1 || { cat "$run/cancel.out"; exit 1; }
array=$(grep -o 'job array [0-9]*' "$run/cancel.out" | grep -o '[0-9]*$')
merge_job=$(grep -o 'merge job [0-9]*' "$run/cancel.out" | grep -o '[0-9]*$')
scancel "${array}_2"
for _ in $(seq 240); do
  squeue -h -j "$array,$merge_job" 2>/dev/null | grep -q . || break
  sleep 1
done
if [ -f "$run/cancel/metrics.json" ]; then
  echo "FAIL: the merge ran although task 2 was cancelled"; cat "$run/cancel.out"; exit 1
fi
"$src/scripts/slurm/compare.sh" --tasks 3 --resubmit-failed --relief "$relief" "$scene" \
  "$run/cancel" "${opts[@]}" > "$run/resubmit2.out" 2>&1 || { cat "$run/resubmit2.out"; exit 1; }
grep -q "resubmitting tasks 2 of 3" "$run/resubmit2.out" || {
  echo "FAIL: expected only the cancelled task 2 to be resubmitted"; cat "$run/resubmit2.out"; exit 1; }
same_metrics "$run/cancel/metrics.json" "$run/local/metrics.json" \
  "a cancelled task cancelled the merge; --resubmit-failed alone finished it"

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

# One image as a job array of bands (render.sh) and a bake as one (bake.sh): each merges to
# exactly what one process writes.
img_opts=(--width 96 --height 61 --spp 4)
"$src/scripts/slurm/render.sh" --tasks 3 --cpus-per-task 2 --relief "$relief" \
  "$src/scenes/demo.json" "$run/image/whole.exr" "${img_opts[@]}" > "$run/render.out" 2>&1 || {
  cat "$run/render.out"; exit 1; }
"$relief" render "$src/scenes/demo.json" -o "$run/image/local.exr" "${img_opts[@]}" -q --no-png
# idiff (openimageio-tools) with no tolerance: every value of every channel equal.
idiff -fail 0 -failpercent 0 -warn 0 "$run/image/whole.exr" "$run/image/local.exr" \
  > "$run/idiff.out" 2>&1 || {
  echo "FAIL: the image merged from 3 bands differs from one process's"; cat "$run/idiff.out"; exit 1; }
echo "OK: 3 bands rendered on the cluster merge to one process's image"
mkdir -p "$run/bake"
"$relief" export "$src/scenes/demo.json" -o "$run/bake/high.gltf" --detail displacement > /dev/null
"$relief" export "$src/scenes/demo.json" -o "$run/bake/low.gltf" --detail none > /dev/null
bake_opts=(--size 64 --samples 1)
"$src/scripts/slurm/bake.sh" --tasks 2 --relief "$relief" "$run/bake/high.gltf" \
  "$run/bake/low.gltf" "$run/bake/tiled" "${bake_opts[@]}" > "$run/bake.out" 2>&1 || {
  cat "$run/bake.out"; exit 1; }
"$relief" bake "$run/bake/high.gltf" "$run/bake/low.gltf" -o "$run/bake/one" "${bake_opts[@]}" -q
for map in normal.png height.png mask.png; do
  cmp -s "$run/bake/tiled/$map" "$run/bake/one/$map" || {
    echo "FAIL: $map of the 2-band bake differs from one process's"; cat "$run/bake.out"; exit 1; }
done
echo "OK: a bake in 2 bands on the cluster gives one process's maps"
