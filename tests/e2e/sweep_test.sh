#!/usr/bin/env bash
# Shards, the merge and sweeps (docs/cluster.md). A study run as two shards (--shard 1/2, 2/2)
# merges into a store holding the single-store run's trials to the bit, which the study command
# then resumes (nothing to run) to the same summary and claims; mismatched stores are refused in
# one line. The tiny AAN sweep (studies/sweeps/tiny_aan.yaml) runs, resumes, reports a table and a
# heat map per claim; its first point equals the study run alone with that point's configuration;
# its two shards merge into the whole sweep; under mpirun (also through scripts/cluster/study.sbatch)
# it is bit-identical; bad sweep files are one-line errors.
set -u
cli=${ARMREHAB:?set ARMREHAB to the armrehab binary}
src=${ARMREHAB_SOURCE_DIR:-.}
py=/usr/bin/python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); echo "ok   $name"; else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
one_error_line() {  # one_error_line PATTERN FILE: exactly one line on stderr, an armrehab error matching
  [[ $(wc -l < "$2") -eq 1 ]] && grep -q "^armrehab: error: .*$1" "$2"
}

cat > "$dir/small.yaml" <<'YAML'
study: e2e_merge
description: a small interaction check for the merge test
seed: 4
subjects: [{name: A, body_mass: 70, height: 1.7}, {name: B, body_mass: 85, height: 1.82}]
conditions: [able_transparent, emu_transparent]
trials: 2
trial_duration: 0.5
YAML
sed 's/trial_duration: 0.5/trial_duration: 0.6/' "$dir/small.yaml" > "$dir/other.yaml"

# Every complete trial's identity and bits (job key with an optional prefix removed).
digest() {  # digest DB [PREFIX]
  "$py" "$(dirname "$0")/store_digest.py" "$1" "${2:-}"
}
# The summary JSON without what differs between runs (the store's path and the run's counts).
same_summary() {  # same_summary A.json B.json
  "$py" - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for j in (a, b):
    j.pop("db"); j.pop("run")
sys.exit(0 if a == b else 1)
PY
}

# --- A study in two shards, merged ---
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/full.db" --json "$dir/full.json" --workers 2 --quiet
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/s1.db" --shard 1/2 --workers 2 --quiet
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/s2.db" --shard 2/2 --workers 2 --quiet
read -r n_full h_full < <(digest "$dir/full.db")
read -r n1 _ < <(digest "$dir/s1.db")
check "the two shards split the study's 8 trials" test "$n_full" = 8 -a "$n1" = 4
"$cli" store merge "$dir/s1.db" "$dir/s2.db" --out "$dir/merged.db" > "$dir/merge.out"
check "store merge reports its throughput" grep -q "^merged 2 stores .* 8 trials .*trials/s" "$dir/merge.out"
read -r n h < <(digest "$dir/merged.db")
check "the merged store holds the single-store run's trials, bit for bit" test "$n $h" = "$n_full $h_full"
"$cli" study interaction --config "$dir/small.yaml" --db "$dir/merged.db" --json "$dir/merged.json" --quiet
check "the study resumes the merged store with nothing to run" \
  "$py" -c "import json,sys; r=json.load(open('$dir/merged.json'))['run']; sys.exit(not (r['trials_done']==0 and r['trials_skipped']==8))"
check "... and its summary and claims equal the single-store run's" same_summary "$dir/full.json" "$dir/merged.json"
"$cli" report "$dir/merged.db" --out "$dir/merged_report" > /dev/null 2>&1
check "armrehab report reads the merged store" test -s "$dir/merged_report/index.html"

"$cli" store merge "$dir/full.db" "$dir/s1.db" --out "$dir/overlap.db" > "$dir/overlap.out"
read -r n h < <(digest "$dir/overlap.db")
check "a job complete in two stores, identical, is kept once" \
  test "$n $h" = "$n_full $h_full" -a "$(grep -c '4 complete in two stores' "$dir/overlap.out")" = 1
cp "$dir/s1.db" "$dir/s1x.db"
"$py" -c "import sqlite3; c=sqlite3.connect('$dir/s1x.db'); c.execute(\"update trials set metrics_json='{\\\"x\\\": 1}' where idx=2\"); c.commit()"
"$cli" store merge "$dir/full.db" "$dir/s1x.db" --out "$dir/bad.db" 2> "$dir/err"; rc=$?
check "a job complete in two stores but different is refused in one line" \
  test $rc -ne 0 -a ! -e "$dir/bad.db" -a "$(grep -c "full.db.*s1x.db\|s1x.db.*full.db" "$dir/err")" = 1
check "... naming the trial" one_error_line "both completed trial 2 with a different metric" "$dir/err"
"$cli" study interaction --config "$dir/other.yaml" --db "$dir/o2.db" --shard 2/4 --workers 2 --quiet
"$cli" store merge "$dir/s1.db" "$dir/o2.db" --out "$dir/bad.db" 2> "$dir/err"
check "stores of other configurations are refused, naming both and the line" \
  one_error_line "s1.db and .*o2.db hold different study configurations (.*trial_duration: 0.5' vs 'trial_duration: 0.6')" "$dir/err"
cp "$dir/s2.db" "$dir/s2v.db"
"$py" -c "import sqlite3; c=sqlite3.connect('$dir/s2v.db'); c.execute(\"update meta set value='0.0.0-other' where key='software_version'\"); c.commit()"
"$cli" store merge "$dir/s1.db" "$dir/s2v.db" --out "$dir/bad.db" 2> "$dir/err"
check "stores of other software versions are refused" one_error_line "differ in software_version (.*0.0.0-other')" "$dir/err"
"$cli" store merge "$dir/s1.db" "$dir/s2.db" --out "$dir/merged.db" 2> "$dir/err"
check "an existing --out is never overwritten" one_error_line "exists" "$dir/err"

# --- The tiny sweep ---
tiny="$src/studies/sweeps/tiny_aan.yaml"
start=$(date +%s%N)
"$cli" sweep "$tiny" --db "$dir/sw.db" --workers 2 --json "$dir/sw.json" --report "$dir/sw_report" > "$dir/sw.out" 2>&1
check "the tiny sweep runs its 4 points" grep -q "aan sweep: 4 points, 8 trials run" "$dir/sw.out"
echo "     tiny sweep: $(( ($(date +%s%N) - start) / 1000000 )) ms for 4 points (8 trials)"
check "every point's sessions are tagged with its values" \
  test "$("$py" -c "import sqlite3; print(sqlite3.connect('$dir/sw.db').execute(\"select count(distinct substr(job_key, 1, instr(job_key, '/'))) from sessions where job_key like 'aan.gamma=%,aan.beta.fraction=%/%'\").fetchone()[0])")" = 4
n_claims=$("$py" -c "import json; print(len(json.load(open('$dir/sw.json'))['points'][0]['claims']))")
check "the report has a table and a heat map for each claim" \
  test "$n_claims" -gt 0 -a "$(ls "$dir/sw_report"/sweep_*.png | wc -l)" = "$n_claims" \
       -a "$(grep -c '<table class="claims">' "$dir/sw_report/index.html")" = "$n_claims" \
       -a -s "$dir/sw_report/sweep_claims.csv"
"$cli" report "$dir/sw.db" --out "$dir/wrong" 2> "$dir/err"
check "armrehab report on a sweep store points to the sweep's report" one_error_line "is a sweep's store; its report is .armrehab sweep" "$dir/err"
"$cli" sweep "$tiny" --db "$dir/sw.db" --workers 2 --json "$dir/sw2.json" --quiet
check "a rerun resumes: nothing to run, the same claims" \
  "$py" -c "import json,sys; a,b=(json.load(open(p)) for p in ('$dir/sw.json','$dir/sw2.json')); sys.exit(not (b['run']['trials_done']==0 and a['points']==b['points']))"

# The first point is the study run alone with that point's configuration.
"$cli" study aan --config "$dir/sw.db.points/p0001.yaml" --db "$dir/p1.db" --json "$dir/p1.json" --quiet
read -r n h < <(digest "$dir/p1.db")
read -r ns hs < <(digest "$dir/sw.db" "aan.gamma=4,aan.beta.fraction=1/")
check "a point's trials equal the study run alone with its configuration" test "$ns $hs" = "$n $h" -a "$n" = 2
check "... and so do its claims" "$py" - "$dir/sw.json" "$dir/p1.json" <<'PY'
import json, sys
sw, st = (json.load(open(p)) for p in sys.argv[1:3])
a = [(c["id"], c["value"], c["holds"]) for c in sw["points"][0]["claims"]]
b = [(c["id"], c["value"], c["holds"]) for c in st["claims"]]
sys.exit(0 if a == b else 1)
PY

# Two shards of the sweep, merged, are the whole sweep.
"$cli" sweep "$tiny" --db "$dir/swa.db" --shard 1/2 --workers 2 --quiet
"$cli" sweep "$tiny" --db "$dir/swb.db" --shard 2/2 --workers 2 --quiet
"$cli" store merge "$dir/swa.db" "$dir/swb.db" --out "$dir/swm.db" > /dev/null
read -r n h < <(digest "$dir/sw.db")
read -r nm hm < <(digest "$dir/swm.db")
check "a sweep's two shards merge into the whole sweep" test "$nm $hm" = "$n $h"

# The shipped example: every point's configuration loads; its size is docs/cluster.md's.
(cd "$src" && "$cli" sweep studies/sweeps/aan_gamma_beta.yaml --db "$dir/example.db" --list) > "$dir/list.out"
check "studies/sweeps/aan_gamma_beta.yaml: 9 points, 180 jobs, 7200 trials" \
  grep -q "^aan sweep studies/sweeps/aan_gamma_beta.yaml: 9 points, 180 jobs, 7200 trials" "$dir/list.out"
check "... and aan.gamma is gains.gamma" grep -q "aan.gamma -> gains.gamma: 4, 8, 16" "$dir/list.out"

# Bad sweep files: one line each.
bad() {  # bad NAME PATTERN AXES...
  local name=$1 pattern=$2; shift 2
  { echo "study: aan"; echo "base: $src/studies/aan_comparison.yaml"; printf '%s\n' "$@"; } > "$dir/bad.yaml"
  "$cli" sweep "$dir/bad.yaml" --db "$dir/bad_sweep.db" --quiet 2> "$dir/err"
  check "$name" one_error_line "$pattern" "$dir/err"
}
bad "unknown parameter" "unknown parameter aan.gama" "axes:" "  aan.gama: [4]"
bad "value outside its range" "point aan.gamma=-1: .*gains.gamma = -1 is invalid: expected a number in \\[1e-06, 1000\\]" "axes:" "  aan.gamma: [-1]"
bad "empty axis" "axes.aan.gamma is empty" "axes:" "  aan.gamma: []"
bad "duplicated key" "axes.aan.gamma is given twice, at lines 4 and 5" "axes:" "  aan.gamma: [4]" "  aan.gamma: [8]"
bad "a word where a number belongs" "'x' is not a number" "axes:" "  aan.gamma: [x]"

# --- Under mpirun ---
mpiexec=${ARMREHAB_MPIEXEC:-$(command -v mpirun || true)}
if "$cli" cluster info | grep -q "^mpi: yes" && [[ -n "$mpiexec" ]]; then
  mpi=("$mpiexec" --oversubscribe)
  [[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)
  export OMPI_MCA_btl_vader_single_copy_mechanism=none
  "${mpi[@]}" -np 1 "$cli" sweep "$tiny" --db "$dir/sw1.db" --quiet > /dev/null 2> "$dir/err"
  check "mpirun with one rank is refused, as the study command does" grep -q "^armrehab: error: mpirun with 1 rank" "$dir/err"
  # The Slurm script's command line, through mpirun: 3 ranks (rank 0 coordinates, two run jobs).
  LAUNCHER="${mpi[*]} -np 3" SWEEP="$tiny" DB="$dir/sbatch.db" ARMREHAB="$cli" \
    bash "$src/scripts/cluster/study.sbatch" > /dev/null 2>&1
  read -r nm hm < <(digest "$dir/sbatch.db")
  check "mpirun -np 3 (scripts/cluster/study.sbatch with SWEEP): bit-identical to the threaded sweep" test "$nm $hm" = "$n $h"
  # Per-node shard stores: 4 ranks as 2 nodes of 2, each node's first rank writing its own store.
  "${mpi[@]}" -np 4 -x ARMREHAB_RANKS_PER_NODE=2 "$cli" sweep "$tiny" --shard-dir "$dir/nodes" --quiet > /dev/null 2>&1
  "$cli" store merge "$dir/nodes/sweep_tiny_aan_node_1_of_2.db" "$dir/nodes/sweep_tiny_aan_node_2_of_2.db" \
    --out "$dir/nodes.db" > /dev/null
  read -r nm hm < <(digest "$dir/nodes.db")
  check "--shard-dir: two nodes' stores merge into the threaded sweep, bit for bit" test "$nm $hm" = "$n $h"
  "${mpi[@]}" -np 4 -x ARMREHAB_RANKS_PER_NODE=2 "$cli" study interaction --config "$dir/small.yaml" \
    --shard-dir "$dir/inodes" --quiet > /dev/null 2>&1
  "$cli" store merge "$dir"/inodes/e2e_merge_node_*_of_2.db --out "$dir/inodes.db" > /dev/null
  read -r nm hm < <(digest "$dir/inodes.db")
  check "--shard-dir: the same for a study" test "$nm $hm" = "$n_full $h_full"
else
  echo "(no MPI: the mpirun part is not run)"
fi

echo "$pass passed, $fail failed"
exit $((fail > 0))
