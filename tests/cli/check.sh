# Sourced by the CLI test scripts: check NAME COMMAND... passes when the command succeeds
# (its output goes to $work/NAME.log, shown on failure); counts in $passed and $failed.
passed=0 failed=0
check() {
  local name=$1; shift
  if "$@" >"$work/$name.log" 2>&1; then passed=$((passed + 1)); echo "PASS $name"
  else failed=$((failed + 1)); echo "FAIL $name"; sed 's/^/    /' "$work/$name.log"; fi
}
