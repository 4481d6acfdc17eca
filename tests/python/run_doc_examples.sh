#!/usr/bin/env bash
# Runs every ```python block of docs/python.md with Debian's interpreter, as users would.
# Usage: run_doc_examples.sh DOC.md MODULE_DIR
set -euo pipefail
doc="$1"
module_dir="$2"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Split the fenced python blocks into files.
awk -v dir="$work" '
  /^```python$/ { n++; file = sprintf("%s/example%02d.py", dir, n); inblock = 1; next }
  /^```$/ && inblock { inblock = 0; close(file); next }
  inblock { print > file }
' "$doc"
count=$(ls "$work"/example*.py 2>/dev/null | wc -l)
if [ "$count" -eq 0 ]; then
  echo "no python examples found in $doc" >&2
  exit 1
fi
failed=0
for f in "$work"/example*.py; do
  echo "== $(basename "$f")"
  if ! PYTHONPATH="$module_dir" "$python" "$f"; then
    echo "FAILED: $(basename "$f")" >&2
    failed=$((failed + 1))
  fi
done
echo "$count examples, $failed failed"
[ "$failed" -eq 0 ]
