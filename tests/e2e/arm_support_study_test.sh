#!/usr/bin/env bash
# End to end: the arm-support controller through `armrehab run` (support, notices of each elbow
# sensor fault, errors), and the validation study at a small size into its store and report.
SUITE=arm_support_study
source "$(dirname "$0")/lib.sh"

expect_json "run with arm_support: the support settles, no notice" '
assert j["final_state"] == "enabled", j["final_state"]
assert j["controller_notices"] == [], j["controller_notices"]
assert max(j["peak_torque"]) <= 48.5
' run --robot emu --controller arm_support --duration 1.5 --support 0.8
for f in tracker_loss:posture_missing tracker_freeze:posture_stale tracker_offset:posture_upper_arm_length; do
  expect_json "run with ${f%%:*}: the notice ${f#*:}" "
whats = [n['what'] for n in j['controller_notices']]
assert whats == ['${f#*:}'], whats
assert 0.5 <= j['controller_notices'][0]['time'] < 0.7, j['controller_notices']
assert j['final_state'] == 'enabled'
" run --robot emu --controller arm_support --duration 1.5 --fault "${f%%:*}@0.5"
done
expect_error "arm_support on the ABLE" run --robot able --controller arm_support --duration 1
run run --robot emu --controller arm_support --duration 1 --support 1.5
[[ $(rc) -ne 0 ]] && grep -q -- "--support" "$tmp/err" && pass "support level out of range" ||
  fail "support level out of range"

python3 - "$tmp/small.yaml" <<'PY'
import sys
text = """
study: arm_support_small
description: a small validation for the end-to-end test
seed: 3
subjects: [{name: A, body_mass: 72, height: 1.74, motor_noise: 0.02}]
subject: {stiffness: [20, 20, 10, 10], damping: [2.0, 2.0, 1.0, 1.0], delay: 0.05, reflex_fraction: 0.5, noise_tau: 0.03, adaptation: two_state, adaptation_rates: {a_fast: 0.92, b_fast: 0.03, a_slow: 0.996, b_slow: 0.004, a_single: 0.99, b_single: 0.013}, visual_delay: 0.1, visual_gain: 50, plan_noise: 0.004, shoulder: rhythm, clavicle_length: 0.15, rhythm_scale: 1.0}
hold:
  levels: [0.0, 1.0]
  abduction_deg: [0]
  flexion_deg: [30]
  elbow_deg: [90]
  rotation_deg: 0
  hold_time: 3.0
  measure_window: 0.5
  stiffness: 150
  damping: 8
reach:
  levels: [0.0, 0.5]
  repetitions: 1
  gravity_fraction: 0.5
"""
open(sys.argv[1], "w").write(text)
PY
db="$tmp/as.db"
expect_ok "study arm-support, small" study arm-support --config "$tmp/small.yaml" --db "$db" --json "$tmp/as.json" --quiet
cp "$tmp/as.json" "$tmp/out"
check_json "summary: holds and reaches, the reduction claim" '
c = j["conditions"]
assert c["hold_100"]["shoulder_torque"]["median"] < 0.1 * c["hold_0"]["shoulder_torque"]["median"], c
assert abs(c["hold_100"]["support_force"]["median"] - c["hold_100"]["f_eq"]["median"]) < 1.0
for r in ("reach_0", "reach_50"):
    assert c[r]["accuracy"]["n"] == 6, c[r]
claims = {x["id"]: x for x in j["claims"]}
assert claims["arm_support.1"]["holds"], claims["arm_support.1"]
assert "arm_support.4" in claims
'
expect_ok "report of the validation" report "$db" --out "$tmp/report"
[[ -s "$tmp/report/index.html" ]] && grep -q "arm_support.1" "$tmp/report/index.html" && pass "report shows the claims" ||
  fail "report shows the claims"
cat >"$tmp/far.yaml" <<'YAML'
study: far
description: unreachable
seed: 1
subjects: [{name: A, body_mass: 72, height: 1.74}]
subject: {stiffness: [20, 20, 10, 10], damping: [2.0, 2.0, 1.0, 1.0], delay: 0.05, reflex_fraction: 0.5, noise_tau: 0.03, adaptation: two_state, adaptation_rates: {a_fast: 0.92, b_fast: 0.03, a_slow: 0.996, b_slow: 0.004, a_single: 0.99, b_single: 0.013}, visual_delay: 0.1, visual_gain: 50, plan_noise: 0.004, shoulder: rhythm, clavicle_length: 0.15, rhythm_scale: 1.0}
hold: {levels: [0.0], abduction_deg: [0], flexion_deg: [-60], elbow_deg: [0], rotation_deg: 0, hold_time: 2, measure_window: 0.5, stiffness: 150, damping: 8}
reach: {levels: [0.0], repetitions: 1, gravity_fraction: 0.5}
YAML
expect_error "a posture out of the EMU's reach" study arm-support --config "$tmp/far.yaml" --db "$tmp/far.db"
finish
