# The shared harness of the end-to-end scripts. A script sets SUITE (its name in the summary
# line), sources this file, runs its checks and ends with `finish`. ARMREHAB is the binary.
set -u

if [[ -z "${ARMREHAB:-}" || ! -x "${ARMREHAB}" ]]; then
  echo "${SUITE:-e2e}: set ARMREHAB to the armrehab binary (got '${ARMREHAB:-}')" >&2
  exit 2
fi

passed=0
failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

pass() { passed=$((passed + 1)); echo "ok   $1"; }
fail() { failed=$((failed + 1)); echo "FAIL $1${2:+: $2}"; }

# run ARGS...: runs the CLI, leaving stdout, stderr and the exit code in $tmp.
run() {
  "$ARMREHAB" "$@" >"$tmp/out" 2>"$tmp/err"
  echo $? >"$tmp/rc"
}
rc() { cat "$tmp/rc"; }

# expect_ok NAME ARGS...: exit code 0 and nothing on stderr.
expect_ok() {
  local name=$1
  shift
  run "$@"
  if [[ $(rc) -eq 0 && ! -s "$tmp/err" ]]; then
    pass "$name"
  else
    fail "$name" "exit $(rc), stderr: $(head -c 300 "$tmp/err")"
  fi
}

# expect_error NAME ARGS...: non-zero exit, exactly one stderr line starting "armrehab: error:",
# nothing on stdout.
expect_error() {
  local name=$1
  shift
  run "$@"
  local lines
  lines=$(wc -l <"$tmp/err")
  if [[ $(rc) -ne 0 && $lines -eq 1 && ! -s "$tmp/out" ]] &&
    head -n 1 "$tmp/err" | grep -q '^armrehab: error:'; then
    pass "$name"
  else
    fail "$name" "exit $(rc), $lines stderr lines: $(head -c 300 "$tmp/err")"
  fi
}

# check_json NAME PYTHON: runs PYTHON with j = the JSON of the last stdout (after JSON_PRELUDE,
# if the script sets one, and with near(a, b, tol) for lists); passes if it exits 0.
check_json() {
  local name=$1 code=$2
  local msg
  if msg=$(python3 - "$tmp/out" 2>&1 <<EOF
import json, math, sys
with open(sys.argv[1]) as f:
    j = json.load(f)
def near(a, b, tol=1e-12):
    assert len(a) == len(b), (a, b)
    for x, y in zip(a, b):
        assert abs(x - y) <= tol, (a, b)
${JSON_PRELUDE:-}
$code
EOF
  ); then
    pass "$name"
  else
    fail "$name" "$(echo "$msg" | tail -n 1)"
  fi
}

# expect_json NAME PYTHON ARGS...: exit 0 and an empty stderr for ARGS, then check_json.
expect_json() {
  local name=$1 code=$2
  shift 2
  run "$@"
  if [[ $(rc) -ne 0 || -s "$tmp/err" ]]; then
    fail "$name" "exit $(rc), stderr: $(head -c 300 "$tmp/err")"
    return
  fi
  check_json "$name" "$code"
}

# finish: the summary line that CTest's output shows, and the exit status.
finish() {
  echo "$SUITE: $passed passed, $failed failed"
  [[ $failed -eq 0 ]]
}
