#!/usr/bin/env bash
# End to end: virtual stroke patients through `armrehab subject describe` (the fields, the same
# seed giving the same patient, a profile file, the one-line errors), and the workspace-load
# study at a tiny size into its store, summary and report.
SUITE=patients
source "$(dirname "$0")/lib.sh"

expect_json "describe a severe patient" '
assert j["band"] == "severe"
for joint in ("abduction", "flexion", "rotation", "elbow"):
    assert joint in j["mas"] and joint in j["weakness"] and joint in j["spasticity"], joint
    s = j["spasticity"][joint]
    assert set(s) >= {"threshold_deg", "mu_s", "stiffness_nm_per_rad", "damping_nms_per_rad"}, s
    assert 0 < j["weakness"][joint]["fraction_positive"] <= 1
mas = j["mas"]["elbow"]
assert abs(j["spasticity"]["elbow"]["threshold_deg"] - (73.37 - 5.70 * mas)) < 1e-9
assert j["spasticity"]["elbow"]["mu_s"] == 0.25
assert len(j["synergy"]["matrix"]) == 4 and all(len(r) == 4 for r in j["synergy"]["matrix"])
assert j["synergy"]["matrix"][3][0] > 0
assert 50 <= j["body_mass_kg"] <= 95 and 1.58 <= j["height_m"] <= 1.90
assert j["noise"]["coefficient"] > j["noise"]["healthy_coefficient"]
' subject describe --profile severe --seed 7 --json
cp "$tmp/out" "$tmp/first.json"
run subject describe --profile severe --seed 7 --json
cmp -s "$tmp/out" "$tmp/first.json" && pass "same seed, same patient" || fail "same seed, same patient"
run subject describe --profile severe --seed 8 --json
cmp -s "$tmp/out" "$tmp/first.json" && fail "another seed, another patient" || pass "another seed, another patient"
expect_ok "describe as text" subject describe --profile mild --seed 1

cat >"$tmp/p.yaml" <<'YAML'
body_mass: 70
height: 1.70
weakness: {abduction: 0.5, flexion: 0.6, rotation: 0.9, elbow: {positive: 0.7, negative: 0.4}}
spasticity: {mas: {abduction: 1, flexion: 1, elbow: 1.5}}
YAML
expect_json "describe a profile file" '
assert j["band"] == "custom"
assert j["enabled"] == {"weakness": True, "synergy": False, "spasticity": True, "precision": False}, j["enabled"]
assert j["weakness"]["elbow"]["fraction_negative"] == 0.4
assert abs(j["spasticity"]["elbow"]["threshold_deg"] - (73.37 - 5.70 * 1.5)) < 1e-9
' subject describe --profile "$tmp/p.yaml" --json

expect_error "an unknown band" subject describe --profile very_severe --seed 1
grep -q "very_severe" "$tmp/err" && pass "the error names the band" || fail "the error names the band"
printf 'body_mass: 70\nheight: 1.7\nspasticity: {mas: {abduction: 1, flexion: 1, elbow: 5}}\n' >"$tmp/mas.yaml"
expect_error "MAS outside 0-4" subject describe --profile "$tmp/mas.yaml"
grep -q "spasticity.mas.elbow = 5" "$tmp/err" && pass "the error names the MAS field" || fail "the error names the MAS field"
printf 'body_mass: 70\nheight: 1.7\nweakness: {abduction: 0, flexion: 1, rotation: 1, elbow: 1}\n' >"$tmp/w.yaml"
expect_error "weakness 0" subject describe --profile "$tmp/w.yaml"
grep -q "weakness.abduction = 0" "$tmp/err" && pass "the error names the weakness field" ||
  fail "the error names the weakness field"
printf 'body_mass: 70\nheight: 1.7\nspasticity: {mas: {abduction: 1, flexion: 1, elbow: 1}, reflex_gain: -1}\n' >"$tmp/g.yaml"
expect_error "a negative reflex gain" subject describe --profile "$tmp/g.yaml"
grep -q "reflex_gain = -1" "$tmp/err" && pass "the error names the gain" || fail "the error names the gain"

# The tiny workspace-load study, shared with the Python tests.
cp "$(dirname "$0")/../support/workspace_load_tiny.yaml" "$tmp/ws.yaml"
db="$tmp/ws.db"
expect_ok "study workspace-load, tiny" study workspace-load --config "$tmp/ws.yaml" --db "$db" --json "$tmp/ws.json" --quiet
cp "$tmp/ws.json" "$tmp/out"
check_json "summary: areas per cohort and support, the claims" '
a = {(x["cohort"], x["support"]): x for x in j["areas"]}
assert set(a) == {("healthy", 1.0), ("healthy", 0.0), ("severe", 1.0), ("severe", 0.0)}, a
for x in j["areas"]:
    assert x["area_cm2_mean"] > 0 and x["n"] == 1, x
assert a[("severe", 0.0)]["area_cm2_mean"] < a[("healthy", 0.0)]["area_cm2_mean"], a
ids = {c["id"] for c in j["claims"]}
assert "workspace_load.3" in ids, ids
assert j["run"]["trials_total"] == 16
'
expect_ok "report of the study" report "$db" --out "$tmp/report"
[[ -s "$tmp/report/index.html" ]] && pass "report written" || fail "report written"

# The AAN strategies on a severe patient, the built-in protocol shrunk to 6 short trials.
src=${ARMREHAB_SOURCE_DIR:-$(dirname "$0")/../..}
sed -e 's/^trials: 40/trials: 6/' -e 's/^trial_duration: 10.0/trial_duration: 2.0/' \
  -e 's/relaxed: \[26, 30\], zero_gains_after: 35, new_coordination: \[36, 40\]/relaxed: [4, 4], zero_gains_after: 5, new_coordination: [6, 6]/' \
  -e 's/segment_time: 2.5/segment_time: 0.5/' -e 's/^study: aan_comparison/study: aan_tiny/' \
  "$src/studies/aan_comparison.yaml" >"$tmp/aan.yaml"
expect_ok "study aan on a severe cohort" study aan --config "$tmp/aan.yaml" --cohort severe --subjects 1 \
  --db "$tmp/aan.db" --json "$tmp/aan.json" --quiet
cp "$tmp/aan.json" "$tmp/out"
check_json "cohort table and the hypothesis" '
rows = {r["strategy"]: r for r in j["cohort_table"]}
assert set(rows) == {"EEB", "JBJ", "SJB"}, rows
for r in rows.values():
    assert r["cohort"] == "severe" and r["kp_mean"] > 0 and r["joint_error"] > 0, r
    # The cuff forces: a peak is at least the RMS of the same trials.
    assert 0 < r["cuff_force_rms"] <= r["cuff_force_peak"], r
assert "aan_patient.1" in {c["id"] for c in j["claims"]}
'
# The misalignment goes into the store as the other studies do, for the report.
if /usr/bin/python3 -c '
import json, sqlite3, sys
v = sqlite3.connect(sys.argv[1]).execute("select value from meta where key = ?", ("misalignment",)).fetchone()
m = json.loads(v[0])
assert m["shoulder"] == "rhythm" and 0 < m["mean_mm"] <= m["max_mm"] and m["postures"] > 0, m
' "$tmp/aan.db"; then pass "the AAN store holds the misalignment"; else fail "the AAN store holds the misalignment"; fi
# --extensions adds SJB_PJ and BLEND to the configured strategies, the FIXED_PD comparator kept.
expect_ok "study aan --extensions" study aan --config "$tmp/aan.yaml" --subjects 1 --extensions \
  --db "$tmp/ext.db" --json "$tmp/ext.json" --quiet
cp "$tmp/ext.json" "$tmp/out"
check_json "the extensions beside the configured strategies" '
assert set(j["strategies"]) == {"EEB", "JBJ", "SJB", "FIXED_PD", "SJB_PJ", "BLEND"}, sorted(j["strategies"])
'
run study aan --config "$tmp/aan.yaml" --cohort awful --db "$tmp/bad.db"
[[ $(rc) -ne 0 ]] && grep -q -- "--cohort" "$tmp/err" && pass "an unknown cohort" || fail "an unknown cohort"
finish
