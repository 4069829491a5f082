#!/usr/bin/env bash
# End to end: `--sensitivity` of the transparency, force-field and arm-support studies on tiny configurations
# (one subject, one repetition or 2 % of the trials, the sensitivity block cut to two or one
# parameters, about 10-20 s): the summary's rows {parameter, low, high, source, claims_low,
# claims_high} are the configured ones, their claim ids are the study's, and the report shows the
# table and the shoulder misalignment.
SUITE=sensitivity
source "$(dirname "$0")/lib.sh"
studies="$(dirname "$0")/../../studies"

# Keeps the sensitivity rows whose key matches $2, on a one-subject cohort.
cut_block() {
  grep -v -- "- {key: subject\." "$1" | sed 's/^  subjects: 2$/  subjects: 1/' >"$tmp/cut.yaml"
  grep -E -- "- \{key: subject\.($2)," "$1" >>"$tmp/cut.yaml"
}
cut_block "$studies/transparency.yaml" "visual_delay|clavicle_length"
cp "$tmp/cut.yaml" "$tmp/tr.yaml"
cut_block "$studies/force_field.yaml" "rhythm_scale"
cp "$tmp/cut.yaml" "$tmp/ff.yaml"
# The arm-support study cut to 2 postures and one repetition of the reaches.
cut_block "$studies/arm_support.yaml" "rhythm_scale"
sed -e 's/^  abduction_deg: \[0, 30\]/  abduction_deg: [30]/' -e 's/^  flexion_deg: \[0, 15, 30, 45, 60\]/  flexion_deg: [0, 60]/' \
  -e 's/^  elbow_deg: \[60, 100\]/  elbow_deg: [100]/' -e 's/^  repetitions: 2/  repetitions: 1/' \
  -e 's/^  levels: \[0.0, 0.5, 1.0\]/  levels: [0.0, 1.0]/' "$tmp/cut.yaml" >"$tmp/as.yaml"

expect_ok "study transparency --sensitivity, tiny" study transparency --config "$tmp/tr.yaml" --subjects 1 \
  --repetitions 1 --sensitivity --db "$tmp/tr/tr.db" --json "$tmp/tr.json" --quiet
cp "$tmp/tr.json" "$tmp/out"
check_json "transparency: the two configured rows, claim ids of the study, the misalignment" '
ids = {c["id"] for c in j["claims"]}
rows = j["sensitivity"]
assert [r["parameter"] for r in rows] == ["subject.visual_delay", "subject.clavicle_length"], rows
assert (rows[0]["low"], rows[0]["high"]) == (0.09, 0.12), rows[0]
assert (rows[1]["low"], rows[1]["high"]) == (0.13, 0.17), rows[1]
for r in rows:
    assert set(r) == {"parameter", "low", "high", "source", "claims_low", "claims_high"}, r
    assert r["source"], r
    assert set(r["claims_low"]) <= ids and set(r["claims_high"]) <= ids, (r, ids)
c = j["sensitivity_cohort"]
assert c["subjects"] == 1 and set(c["claims_at_defaults"]) <= ids, c
m = j["misalignment"]
assert m["shoulder"] == "rhythm" and m["postures"] == 66, m
assert 0 <= m["mean_mm"] <= m["max_mm"] < 50, m
'
expect_ok "report of the transparency study" report "$tmp/tr/tr.db" --out "$tmp/tr_report"
if grep -q "sensitivity: subject.clavicle_length" "$tmp/tr_report/index.html" &&
  grep -q "shoulder misalignment" "$tmp/tr_report/index.html"; then
  pass "the report shows the sensitivity rows and the misalignment"
else
  fail "the report shows the sensitivity rows and the misalignment"
fi

expect_ok "study force-field --sensitivity, tiny" study force-field --config "$tmp/ff.yaml" --subjects 1 \
  --trials-scale 0.02 --sensitivity --db "$tmp/ff/ff.db" --json "$tmp/ff.json" --quiet
cp "$tmp/ff.json" "$tmp/out"
# The one configured row (rhythm_scale) with claim ids of the study.
one_row='
ids = {c["id"] for c in j["claims"]}
rows = j["sensitivity"]
assert [r["parameter"] for r in rows] == ["subject.rhythm_scale"], rows
assert (rows[0]["low"], rows[0]["high"]) == (0.84, 1.12), rows
assert set(rows[0]["claims_low"]) <= ids and set(rows[0]["claims_high"]) <= ids, (rows, ids)
'
check_json "force-field: the configured row with claim ids of the study" "$one_row"'
assert j["shoulder"] == "rhythm"
'
expect_ok "study arm-support --sensitivity, tiny" study arm-support --config "$tmp/as.yaml" --subjects 1 \
  --sensitivity --db "$tmp/as/as.db" --json "$tmp/as.json" --quiet
cp "$tmp/as.json" "$tmp/out"
check_json "arm-support: the configured row with claim ids of the study" "$one_row"'
c = j["sensitivity_cohort"]
assert c["subjects"] == 1 and set(c["claims_at_defaults"]) <= ids, c
'
# A block without parameters: one line naming the flag.
grep -v -- "- {key: subject\." "$studies/force_field.yaml" | sed 's/^  parameters:$/  parameters: []/' >"$tmp/none.yaml"
expect_error "no sensitivity parameters" study force-field --config "$tmp/none.yaml" --subjects 1 \
  --trials-scale 0.02 --sensitivity --db "$tmp/none/none.db" --quiet
finish
