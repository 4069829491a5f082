#!/usr/bin/env bash
# A study through the command line: Ctrl-C (SIGINT) stops it cleanly after committing what has
# finished; the same command again resumes, keeps every completed trial and never duplicates one;
# a bad configuration is one clear error line.
set -u
cli=${ARMREHAB:?set ARMREHAB to the armrehab binary}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
count_trials() {
  python3 - "$1" <<'PY'
import sqlite3, sys
con = sqlite3.connect(sys.argv[1])
n = con.execute("select count(*) from trials where status = 'complete'").fetchone()[0]
dup = con.execute("select count(*) from (select session_id, idx from trials group by 1, 2 having count(*) > 1)").fetchone()[0]
ok = con.execute("pragma integrity_check").fetchone()[0]
print(n, dup, ok)
PY
}

cat > "$dir/small.yaml" <<'YAML'
study: e2e_small
description: a small interaction check for the end-to-end test
seed: 1
subjects: [{name: A, body_mass: 70, height: 1.7}, {name: B, body_mass: 85, height: 1.82}]
conditions: [able_transparent, able_joint_impedance]
trials: 6
trial_duration: 1.0
YAML

# Interrupt mid-run.
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/s.db" --workers 2 > "$dir/out1" 2> "$dir/err1" &
pid=$!
for _ in $(seq 1 100); do
  grep -q "progress: [1-9]" "$dir/err1" 2>/dev/null && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"; rc=$?
check "interrupted run exits non-zero" test "$rc" -ne 0
check "interrupted run says how to resume" grep -q "rerun the same command" "$dir/err1"
read -r n1 dup1 ok1 < <(count_trials "$dir/s.db")
check "database intact after SIGINT" test "$ok1" = ok
check "some but not all trials committed ($n1)" test "$n1" -ge 1 -a "$n1" -lt 24
check "no duplicate trial" test "$dup1" = 0

# Resume.
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/s.db" --workers 1 > "$dir/out2" 2> "$dir/err2"
check "resumed run succeeds" test $? -eq 0
check "resumed run reports what it kept" grep -q "resuming: $n1 of 24" "$dir/err2"
read -r n2 dup2 ok2 < <(count_trials "$dir/s.db")
check "all 24 trials after resume ($n2)" test "$n2" = 24
check "still no duplicate" test "$dup2" = 0
# A third run does nothing.
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/s.db" --quiet
read -r n3 _ _ < <(count_trials "$dir/s.db")
check "a complete study is left as it is" test "$n3" = 24

# Bad configuration.
sed 's/trials: 6/trials: 0/' "$dir/small.yaml" > "$dir/bad.yaml"
"$cli" study interaction --config "$dir/bad.yaml" --db "$dir/b.db" > /dev/null 2> "$dir/err3"; rc=$?
check "bad config exits non-zero" test "$rc" -ne 0
check "bad config names file, key, value and range" grep -q "bad.yaml: trials = 0 is invalid: expected an integer in \[1, 100\]" "$dir/err3"
check "bad config is one line" test "$(wc -l < "$dir/err3")" -eq 1
check "bad config creates no study file" test ! -e "$dir/b.db"

echo "study: $pass passed, $fail failed"
test "$fail" -eq 0
