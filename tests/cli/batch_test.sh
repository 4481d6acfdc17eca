#!/usr/bin/env bash
# `hdgltf batch` as users run it: manifest errors, failures that stay alone, outputs equal to
# `hdgltf render`, reports, resumption, sharding, shared resources, a stopped batch.
# Usage: batch_test.sh HDGLTF SCENEGEN WORKDIR
set -u
hdgltf=$1 scenegen=$2 work=$3
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check.sh"
# json FILE EXPR: prints EXPR over the parsed file r (a command, so bash -c sees it too).
mkdir -p "$work/bin"
printf '#!/usr/bin/env python3\nimport json, sys\nr = json.load(open(sys.argv[1]))\nprint(eval(sys.argv[2]))\n' > "$work/bin/json"
chmod +x "$work/bin/json"
export PATH="$work/bin:$PATH"

"$scenegen" spheres "$work/spheres.glb" >/dev/null
"$scenegen" materials "$work/materials.glb" >/dev/null
"$scenegen" quad "$work/quad.gltf" >/dev/null
printf '{"asset": {"version": "2.0"}, "nodes": [{"mesh": 7}], "scenes": [{"nodes": [0]}]}' > "$work/broken.gltf"

# 1. Unknown keys and bad values: every error, one line each, naming the line and key; exit 2.
cat > "$work/bad.jsonl" <<EOF2
{"defaults": {"width": 64, "env-cube-sise": 64}}
{"input": "spheres.glb", "output": "a.png", "widht": 32}
# a comment

{"input": "spheres.glb", "output": "b.png", "msaa": "four"}
{"input": "spheres.glb", "output": "c.gif"}
{"input": "spheres.glb", "output": "d.usda", "width": 64}
{"input": "spheres.glb", "output": "e.png", "env-cube-size": 100}
{"output": "f.png"}
[1, 2]
EOF2
check manifest_errors bash -c "
  err=\$('$hdgltf' batch '$work/bad.jsonl' 2>&1 >/dev/null); rc=\$?; echo \"\$err\"
  [ \$rc -eq 2 ] &&
  echo \"\$err\" | grep -q 'bad.jsonl:1: key .env-cube-sise.: unknown key' &&
  echo \"\$err\" | grep -q 'bad.jsonl:2: key .widht.: unknown key' &&
  echo \"\$err\" | grep -q 'bad.jsonl:5: key .msaa.: must be an integer' &&
  echo \"\$err\" | grep -q 'bad.jsonl:6: key .output.: must end in .png or .exr' &&
  echo \"\$err\" | grep -q 'bad.jsonl:7: key .width.: not an option of a convert job' &&
  echo \"\$err\" | grep -q 'bad.jsonl:8: key .env-cube-size.: must be a power of two' &&
  echo \"\$err\" | grep -q 'bad.jsonl:9: key .input.: missing' &&
  echo \"\$err\" | grep -q 'bad.jsonl:10: a job must be a JSON object' &&
  [ \$(echo \"\$err\" | wc -l) -eq 8 ] && [ ! -e '$work/a.png' ]"

# 2. A batch of renders and a convert, one missing input and one broken file among them.
cat > "$work/jobs.jsonl" <<EOF2
{"defaults": {"width": 64, "height": 48}}
{"input": "spheres.glb", "output": "out/spheres.png"}
{"input": "materials.glb", "output": "out/materials.png", "env-rotation": 90}
{"input": "missing.glb", "output": "out/missing.png"}
{"input": "materials.glb", "output": "out/materials.exr", "aov": ["color", "depth", "normal"]}
{"input": "broken.gltf", "output": "out/broken.png"}
{"input": "quad.gltf", "output": "out/quad.usda"}
{"input": "spheres.glb", "output": "out/spheres_orbit.png", "orbit": [30, 70, 6], "msaa": 1}
EOF2
check failures_stay_alone bash -c "
  cd '$work' && '$hdgltf' batch jobs.jsonl --report report.json 2> batch.err; rc=\$?; cat batch.err
  [ \$rc -eq 1 ] && grep -q '^\[3/7\] missing.glb: FAILED: missing.glb' batch.err &&
  grep -q '^\[5/7\] broken.gltf: FAILED: broken.gltf: /nodes/0/mesh' batch.err &&
  [ \$(grep -c ': ok (' batch.err) -eq 5 ] && [ -s out/spheres_orbit.png ] && [ -s out/quad.usda ]"
check report_fields bash -c "
  cd '$work' && [ \"\$(json report.json \"[j['status'] for j in r['jobs']]\")\" = \"['ok', 'ok', 'failed', 'ok', 'failed', 'ok', 'ok']\" ] &&
  [ \"\$(json report.json \"r['jobs'][0]['sha256']\")\" = \"\$(sha256sum out/spheres.png | cut -d' ' -f1)\" ] &&
  [ \"\$(json report.json \"r['summary']['failed']\")\" = 2 ] &&
  json report.json \"all(j['seconds'] >= 0 and 'optionsHash' in j for j in r['jobs'])\" | grep -q True &&
  json report.json \"r['jobs'][2]['error']\" | grep -q 'no such file'"

# 3. Each output is byte-identical to the same `hdgltf render` (PNG, EXR, orbit camera).
check same_as_render bash -c "
  cd '$work' && '$hdgltf' render spheres.glb -o r_spheres.png --width 64 --height 48 -q &&
  '$hdgltf' render materials.glb -o r_materials.png --width 64 --height 48 --env-rotation 90 -q &&
  '$hdgltf' render materials.glb -o r_materials.exr --width 64 --height 48 --aov color,depth,normal -q &&
  '$hdgltf' render spheres.glb -o r_orbit.png --width 64 --height 48 --orbit 30,70,6 --msaa 1 -q &&
  '$hdgltf' convert quad.gltf r_quad.usda 2>/dev/null &&
  cmp r_spheres.png out/spheres.png && cmp r_materials.png out/materials.png && cmp r_materials.exr out/materials.exr &&
  cmp r_orbit.png out/spheres_orbit.png && cmp <(grep -v _textures r_quad.usda) <(grep -v _textures out/quad.usda)"

# 4. Shared between jobs: programs, the environment and decoded images.
check shared_resources bash -c "
  cd '$work' && json report.json \"[r['jobs'][3]['programsCompiled'], r['jobs'][3]['environmentBuilds'], r['jobs'][1]['environmentBuilds'], r['jobs'][3]['imageCacheHits'] > 0, r['jobs'][3]['imagesDecoded']]\" | tee /dev/stderr |
  grep -qx '\[0, 0, 0, True, 0\]'"

# 5. --skip-existing: nothing is redone; a changed option or a damaged output is.
check skip_existing bash -c "
  cd '$work' && '$hdgltf' batch jobs.jsonl --skip-existing --report again.json 2>/dev/null
  [ \"\$(json again.json \"[j['status'] for j in r['jobs']]\")\" = \"['skipped', 'skipped', 'failed', 'skipped', 'failed', 'skipped', 'skipped']\" ] &&
  sed -i 's/\"env-rotation\": 90/\"env-rotation\": 45/' jobs.jsonl && head -c 100 out/spheres.png > out/cut && mv out/cut out/spheres.png &&
  '$hdgltf' batch jobs.jsonl --skip-existing --report third.json 2>/dev/null
  [ \"\$(json third.json \"[j['status'] for j in r['jobs']]\")\" = \"['ok', 'ok', 'failed', 'skipped', 'failed', 'skipped', 'skipped']\" ] &&
  cmp r_spheres.png out/spheres.png"

# 6. --shard K/N: the shards cover the manifest once.
check shards_cover_once bash -c "
  cd '$work' && for k in 0 1 2; do '$hdgltf' batch jobs.jsonl --shard \$k/3 --list; done | cut -f1 | sort -n | tr '\n' ' ' | grep -qx '0 1 2 3 4 5 6 ' &&
  [ \"\$('$hdgltf' batch jobs.jsonl --shard 1/3 --list | cut -f1 | tr '\n' ' ')\" = '1 4 ' ] &&
  [ \"\$(SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=3 SLURM_ARRAY_TASK_COUNT=3 '$hdgltf' batch jobs.jsonl --shard slurm --list | cut -f1 | tr '\n' ' ')\" = '2 5 ' ] &&
  ! '$hdgltf' batch jobs.jsonl --shard 3/3 --list 2>/dev/null && ! env -u SLURM_ARRAY_TASK_ID '$hdgltf' batch jobs.jsonl --shard slurm 2>/dev/null"

# 7. A stopped batch (SIGTERM, as scancel sends) leaves whole outputs and no temporary file.
{
  echo '{"defaults": {"width": 256, "height": 256, "msaa": 8}}'
  for k in $(seq 0 39); do echo "{\"input\": \"materials.glb\", \"output\": \"stop/m$k.png\", \"env-rotation\": $k}"; done
} > "$work/stop.jsonl"
check stopped_batch bash -c "
  cd '$work' && { '$hdgltf' batch stop.jsonl --quiet & pid=\$!; }
  for i in \$(seq 300); do [ -n \"\$(ls stop/*.png 2>/dev/null)\" ] && break; sleep 0.05; done
  sleep 0.3; kill -TERM \$pid; wait \$pid; rc=\$?
  n=\$(ls stop/*.png | wc -l); echo \"exit \$rc, \$n outputs\"
  [ \$rc -eq 143 ] && [ \$n -ge 1 ] && [ \$n -lt 40 ] && [ -z \"\$(ls -A stop | grep hdgltf-tmp)\" ] &&
  for f in stop/*.png; do python3 -c \"import sys; d=open(sys.argv[1],'rb').read(); sys.exit(0 if d.endswith(b'IEND\\xaeB\\x60\\x82') else 1)\" \$f || exit 1; done"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
