#!/usr/bin/env bash
# The batch command on a real Slurm cluster (testenv/slurm/cluster.sh), label "slurm".
#   slurm_test.sh HDGLTF SCENEGEN SLURM_DIR WORK array|cancel
# array:  a job array over a manifest (generated scenes and, when ../shared/corpus is there,
#         corpus assets) writes exactly the files a single `hdgltf batch` writes, byte for byte.
# cancel: one array task is cancelled (scancel) mid-way; the array is re-submitted; every
#         output is then present and identical to the single-process run, the jobs finished
#         before the cancel are skipped (not redone), and no temporary file is left.
# Exit 77 (ctest: skipped) only when the cluster cannot start on this machine.
set -euo pipefail
hdgltf=$1 scenegen=$2 slurmdir=$3 work=$4 case=$5
rm -rf "$work"
mkdir -p "$work/scenes"
cluster="$work/cluster"
status=0
bash "$slurmdir/cluster.sh" start "$cluster" > "$work/cluster.env" || status=$?
if [ "$status" -ne 0 ]; then
  [ "$status" -eq 77 ] && echo "SKIPPED: Slurm cannot start here" >&2
  exit "$status"
fi
trap 'bash "$slurmdir/cluster.sh" stop "$cluster"' EXIT
source "$work/cluster.env"
fail() { echo "FAIL: $*" >&2; for f in "$work"/*/task-*.out; do [ -f "$f" ] && { echo "--- $f"; tail -5 "$f"; } >&2; done; exit 1; }

# The manifest: generated scenes, corpus assets when present, PNG and EXR renders, a convert.
"$scenegen" spheres "$work/scenes/spheres.glb" >/dev/null
"$scenegen" materials "$work/scenes/materials.glb" >/dev/null
"$scenegen" quad "$work/scenes/quad.gltf" >/dev/null
assets=("$work/scenes/spheres.glb" "$work/scenes/materials.glb" "$work/scenes/quad.gltf")
corpus="$(cd "$slurmdir/../.." && pwd)/../shared/corpus"
for a in gltf-transform/DamagedHelmet.glb khronos-sample-models/Cameras.gltf khronos-sample-models/SimpleMeshes.gltf; do
  [ -f "$corpus/$a" ] && assets+=("$corpus/$a")
done
if [ "$case" = cancel ]; then jobs=16 size=160; else jobs=10 size=96; fi
make_manifest() {  # DIR: a manifest with outputs relative to DIR
  mkdir -p "$1"
  {
    echo "{\"defaults\": {\"width\": $size, \"height\": $size}}"
    for k in $(seq 0 $((jobs - 1))); do
      a=${assets[$((k % ${#assets[@]}))]}
      case $((k % 5)) in
        3) echo "{\"input\": \"$a\", \"output\": \"out/job$k.exr\", \"aov\": \"color,depth\", \"env-rotation\": $((k * 30))}" ;;
        4) if [ "$case" = array ]; then echo "{\"input\": \"$a\", \"output\": \"out/job$k.usda\"}";
           else echo "{\"input\": \"$a\", \"output\": \"out/job$k.png\", \"msaa\": 8}"; fi ;;
        *) echo "{\"input\": \"$a\", \"output\": \"out/job$k.png\", \"env-rotation\": $((k * 30))}" ;;
      esac
    done
  } > "$1/jobs.jsonl"
}
make_manifest "$work/single"
"$hdgltf" batch "$work/single/jobs.jsonl" --quiet --report "$work/single/report.json" || fail "the single-process batch failed"
expected=$(cd "$work/single/out" && find . -type f ! -path './*_textures/*' ! -name '*.hdgltf.json' | sort)
[ "$(echo "$expected" | wc -l)" -eq "$jobs" ] || fail "the single-process batch wrote $(echo "$expected" | wc -l) outputs, not $jobs"

compare_outputs() {  # DIR: every output equals the single-process one; no temporary left
  local d=$1
  local got
  got=$(cd "$d/out" && find . -type f ! -path './*_textures/*' ! -name '*.hdgltf.json' | sort)
  [ "$got" = "$expected" ] || fail "outputs differ from the single-process run: $(diff <(echo "$expected") <(echo "$got") | tr '\n' ' ')"
  while read -r f; do cmp -s "$d/out/$f" "$work/single/out/$f" || fail "$f differs from the single-process run"; done <<< "$expected"
  ! find "$d/out" -name '*.hdgltf-tmp-*' | grep -q . || fail "temporary files left: $(find "$d/out" -name '*.hdgltf-tmp-*' | tr '\n' ' ')"
}

count_status() {  # DIR STATUS JOB: reports of array job JOB with this status, one index per line
  python3 - "$@" <<'PY'
import glob, json, sys
d, status, job = sys.argv[1:4]
for f in sorted(glob.glob(f"{d}/report-{job}_*.json")):
    for j in json.load(open(f))["jobs"]:
        if j["status"] == status: print(j["index"])
PY
}

if [ "$case" = array ]; then
  make_manifest "$work/array"
  cd "$work/array"
  job=$(sbatch --parsable --wait --array=0-3 --output="$work/array/task-%a.out" "$slurmdir/render-array.sbatch" "$hdgltf" "$work/array/jobs.jsonl") \
    || fail "the job array failed"
  job=${job%%;*}
  compare_outputs "$work/array"
  done=$(count_status "$work/array" ok "$job" | sort -n | uniq | wc -l)
  total=$(count_status "$work/array" ok "$job" | wc -l)
  [ "$done" -eq "$jobs" ] && [ "$total" -eq "$jobs" ] || fail "the array's reports list $total ok jobs ($done distinct), not $jobs"
  echo "array: $jobs jobs on 4 array tasks, identical to the single process"
  exit 0
fi

# cancel: two tasks of 8 jobs; task 1 is cancelled once it has finished some but not all.
make_manifest "$work/cancel"
cd "$work/cancel"
job=$(sbatch --parsable --array=0-1 --output="$work/cancel/task-%a.out" "$slurmdir/render-array.sbatch" "$hdgltf" "$work/cancel/jobs.jsonl")
job=${job%%;*}
task1() { for k in $(seq 1 2 $((jobs - 1))); do ls "$work/cancel/out/job$k".* 2>/dev/null | grep -v hdgltf.json || true; done; }
cancelled=0
for _ in $(seq 600); do
  n=$(task1 | wc -l)
  if [ "$n" -ge 2 ]; then scancel "${job}_1"; cancelled=1; break; fi
  sleep 0.1
done
[ "$cancelled" -eq 1 ] || fail "task 1 produced no outputs in 60 s"
for _ in $(seq 600); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 0.2; done
before=$(cd "$work/cancel/out" && ls *.hdgltf.json 2>/dev/null | sed 's/\.hdgltf\.json$//' | sort)
missing=$((jobs - $(echo "$before" | grep -c . || true)))
[ "$missing" -gt 0 ] || fail "task 1 finished before it was cancelled: nothing to resume"
state=$(sacct -n -j "${job}_1" -o State 2>/dev/null | head -1 || true)
echo "cancel: task 1 cancelled with $missing of $jobs outputs missing ${state:+(sacct: $state)}"
job2=$(sbatch --parsable --wait --array=0-1 --output="$work/cancel/task2-%a.out" "$slurmdir/render-array.sbatch" "$hdgltf" "$work/cancel/jobs.jsonl") \
  || fail "the re-submitted array failed"
job2=${job2%%;*}
compare_outputs "$work/cancel"
redone=$(count_status "$work/cancel" ok "$job2" | sort -n)
skipped=$(count_status "$work/cancel" skipped "$job2" | sort -n)
[ "$(echo "$redone" | grep -c .)" -eq "$missing" ] || fail "the re-submission rendered $(echo "$redone" | grep -c .) jobs, $missing were missing"
[ "$(printf '%s\n%s\n' "$redone" "$skipped" | grep . | sort -n | uniq -d | wc -l)" -eq 0 ] || fail "a job was both skipped and redone"
[ "$(printf '%s\n%s\n' "$redone" "$skipped" | grep . | sort -n | uniq | wc -l)" -eq "$jobs" ] || fail "the re-submission did not cover every job once"
first=$(count_status "$work/cancel" ok "$job" | sort -n)
dup=$(comm -12 <(echo "$first" | sort) <(echo "$redone" | sort) | grep -c . || true)
[ "$dup" -eq 0 ] || fail "$dup jobs finished before the cancel were rendered again"
echo "cancel: re-submission rendered the $missing missing jobs, skipped $((jobs - missing)), outputs identical"
