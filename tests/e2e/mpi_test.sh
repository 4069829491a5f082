#!/usr/bin/env bash
# A study under mpirun (docs/cluster.md): -np 2 and -np 3 (oversubscribed) give trials
# bit-identical to the threaded run; -np 1 is one clear error; kill -9 of a worker rank stops the
# run with a message, and the same command resumes it with no trial lost or duplicated. A binary
# built without MPI says so when started by a launcher.
set -u
cli=${ARMREHAB:?set ARMREHAB to the armrehab binary}
mpiexec=${ARMREHAB_MPIEXEC:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); echo "ok   $name"; else fail=$((fail + 1)); echo "FAIL: $name"; fi
}

if ! "$cli" cluster info | grep -q "^mpi: yes"; then
  OMPI_COMM_WORLD_SIZE=2 "$cli" study interaction --db "$dir/x.db" > "$dir/out" 2> "$dir/err"
  check "without MPI, a launcher start is one error line" test "$(wc -l < "$dir/err")" = 1
  check "... saying the binary has no MPI" grep -q "^armrehab: error: .*built without MPI" "$dir/err"
  echo "skipped: this armrehab has no MPI ($pass checks passed, $fail failed)"
  exit $((fail > 0))
fi
if [[ -z "$mpiexec" ]]; then mpiexec=$(command -v mpirun || true); fi
if [[ -z "$mpiexec" ]]; then echo "skipped: no mpirun"; exit 0; fi

# mpirun as root needs --allow-run-as-root; a small machine needs --oversubscribe.
mpi=("$mpiexec" --oversubscribe)
[[ $(id -u) -eq 0 ]] && mpi+=(--allow-run-as-root)
export OMPI_MCA_btl_vader_single_copy_mechanism=none  # no ptrace-based copies in containers

cat > "$dir/small.yaml" <<'YAML'
study: e2e_mpi
description: a small interaction check for the MPI test
seed: 4
subjects: [{name: A, body_mass: 70, height: 1.7}, {name: B, body_mass: 85, height: 1.82}]
conditions: [able_transparent, emu_transparent]
trials: 3
trial_duration: 0.5
YAML

# Every complete trial's identity and bits: job, index, times, metrics, each signal's bytes,
# events; and the trials stored twice.
digest() {
  python3 "$(dirname "$0")/store_digest.py" "$1" --duplicates
}

"$cli" study interaction --config "$dir/small.yaml" --db "$dir/ref.db" --workers 2 --quiet
read -r n_ref dup_ref h_ref < <(digest "$dir/ref.db")
check "threaded reference run has 12 trials ($n_ref)" test "$n_ref" = 12

for np in 2 3; do
  "${mpi[@]}" -np "$np" "$cli" study interaction --config "$dir/small.yaml" --db "$dir/np$np.db" \
    > "$dir/out$np" 2> "$dir/err$np"
  rc=$?
  check "mpirun -np $np exits 0 ($rc)" test "$rc" = 0
  read -r n dup h < <(digest "$dir/np$np.db")
  check "mpirun -np $np: 12 trials, none duplicated ($n, $dup)" test "$n" = 12 -a "$dup" = 0
  check "mpirun -np $np: trials bit-identical to the threaded run" test "$h" = "$h_ref"
done
check "the coordinator reports its CPU time" grep -q "coordinator CPU" "$dir/err2"

# Worker ranks with two threads each.
"${mpi[@]}" -np 2 "$cli" study interaction --config "$dir/small.yaml" --db "$dir/t2.db" --workers 2 --quiet
read -r n dup h < <(digest "$dir/t2.db")
check "mpirun -np 2 --workers 2: bit-identical" test "$h" = "$h_ref"

# The Slurm script's command line, through mpirun.
LAUNCHER="${mpi[*]} -np 3" STUDY=interaction DB="$dir/sbatch.db" ARMREHAB="$cli" \
  ARGS="--config $dir/small.yaml" bash "${ARMREHAB_SOURCE_DIR:-.}/scripts/cluster/study.sbatch"
read -r n dup h < <(digest "$dir/sbatch.db")
check "scripts/cluster/study.sbatch under mpirun: bit-identical" test "$h" = "$h_ref"

# Every study runs under mpirun, workspace-load too (it once ran the whole study on every rank).
ws="$(dirname "$0")/../support/workspace_load_tiny.yaml"
"$cli" study workspace-load --config "$ws" --db "$dir/ws_ref.db" --workers 2 --quiet
read -r n_ws _ h_ws < <(digest "$dir/ws_ref.db")
"${mpi[@]}" -np 3 "$cli" study workspace-load --config "$ws" --db "$dir/ws3.db" --quiet > "$dir/wsout" 2> "$dir/wserr"
rc=$?
check "mpirun -np 3 study workspace-load exits 0 ($rc)" test "$rc" = 0
read -r n dup h < <(digest "$dir/ws3.db")
check "mpirun -np 3 study workspace-load: $n_ws trials, none duplicated, bit-identical ($n, $dup)" \
  test "$n" = "$n_ws" -a "$n" -gt 0 -a "$dup" = 0 -a "$h" = "$h_ws"

# One rank: refused, one line.
"${mpi[@]}" -np 1 "$cli" study interaction --config "$dir/small.yaml" --db "$dir/one.db" > "$dir/out1" 2> "$dir/err1"
rc=$?
check "mpirun -np 1 fails" test "$rc" -ne 0
# (mpirun adds its own banner about the failed process; armrehab says one line.)
check "mpirun -np 1: one armrehab error line naming the rank count" \
  bash -c "test \$(grep -c '^armrehab' '$dir/err1') = 1 && grep -q '^armrehab: error: mpirun with 1 rank' '$dir/err1'"

# Fault: kill -9 a worker rank mid-study, then resume.
sed -e 's/trials: 3/trials: 12/' -e 's/study: e2e_mpi/study: e2e_mpi_fault/' "$dir/small.yaml" > "$dir/fault.yaml"
"$cli" study interaction --config "$dir/fault.yaml" --db "$dir/fref.db" --workers 2 --quiet
read -r n_fref _ h_fref < <(digest "$dir/fref.db")
"${mpi[@]}" -np 3 "$cli" study interaction --config "$dir/fault.yaml" --db "$dir/f.db" > "$dir/fout" 2> "$dir/ferr" &
launcher=$!
victim=""
for _ in $(seq 1 300); do
  n=$(python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute(\"select count(*) from trials where status='complete'\").fetchone()[0])" "$dir/f.db" 2>/dev/null || echo 0)
  if [[ "$n" -ge 3 ]]; then
    for p in $(pgrep -P "$launcher"); do
      if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1"; then victim=$p; fi
    done
    break
  fi
  sleep 0.1
done
check "found worker rank 1 after some trials" test -n "$victim"
[[ -n "$victim" ]] && kill -9 "$victim"
wait "$launcher"; rc=$?
check "the killed run exits non-zero ($rc)" test "$rc" -ne 0
check "the killed run says a rerun resumes" grep -q "rerun the same command to resume" "$dir/ferr"
read -r n_mid dup_mid _ < <(digest "$dir/f.db")
check "some but not all trials committed ($n_mid of $n_fref), none duplicated" \
  test "$n_mid" -ge 3 -a "$n_mid" -lt "$n_fref" -a "$dup_mid" = 0
"${mpi[@]}" -np 3 "$cli" study interaction --config "$dir/fault.yaml" --db "$dir/f.db" > "$dir/rout" 2> "$dir/rerr"
rc=$?
check "the rerun exits 0 ($rc)" test "$rc" = 0
check "the rerun resumes" grep -q "resuming: $n_mid of $n_fref trials already complete" "$dir/rerr"
read -r n_end dup_end h_end < <(digest "$dir/f.db")
check "after the rerun: every trial once ($n_end, $dup_end)" test "$n_end" = "$n_fref" -a "$dup_end" = 0
check "after the rerun: bit-identical to the threaded run" test "$h_end" = "$h_fref"

echo "mpi: $pass passed, $fail failed"
exit $((fail > 0))
