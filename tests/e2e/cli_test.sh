#!/usr/bin/env bash
# End-to-end checks of the armrehab command line. Usage: ARMREHAB=path/to/armrehab bash cli_test.sh
SUITE=cli
source "$(dirname "$0")/lib.sh"

# --help and model check.
expect_ok "help exits 0" --help
grep -q "kinematics" "$tmp/out" && pass "help lists kinematics" || fail "help lists kinematics"

expect_ok "model check exits 0" model check
grep -q "EMU + arm" "$tmp/out" && pass "model check mentions EMU + arm" ||
  fail "model check mentions EMU + arm"
grep -q "ABLE + arm" "$tmp/out" && pass "model check mentions ABLE + arm" ||
  fail "model check mentions ABLE + arm"

# EMU kinematics against the closed form (L0 = 0.056, L2 = 0.5, L3 = 0.475 m):
#   F = L2 sin q1 + L3 cos q2 + L0,  p = (-F cos q0, -F sin q0, L2 cos q1 - L3 sin q2).
expect_ok "kinematics emu q=0" kinematics --robot emu --q 0,0,0
check_json "emu p at q=0 is (-0.531, 0, 0.5)" 'near(j["p"], [-0.531, 0.0, 0.5])'

expect_ok "kinematics emu 10,20,30 deg" kinematics --robot emu --q 10,20,30 --deg
check_json "emu p at 10,20,30 deg matches the closed form" '
q0, q1, q2 = (math.radians(v) for v in (10, 20, 30))
L0, L2, L3 = 0.056, 0.5, 0.475
F = L2 * math.sin(q1) + L3 * math.cos(q2) + L0
near(j["p"], [-F * math.cos(q0), -F * math.sin(q0), L2 * math.cos(q1) - L3 * math.sin(q2)])
# Jacobian column q0: dp/dq0 = (F sin q0, -F cos q0, 0).
near([row[0] for row in j["J"]], [F * math.sin(q0), -F * math.cos(q0), 0.0])'

expect_ok "kinematics emu radians" kinematics --robot emu --q 0.1,0.2,0.3
check_json "emu radians and degrees agree" '
q0, q1, q2 = 0.1, 0.2, 0.3
F = 0.5 * math.sin(q1) + 0.475 * math.cos(q2) + 0.056
near(j["p"], [-F * math.cos(q0), -F * math.sin(q0), 0.5 * math.cos(q1) - 0.475 * math.sin(q2)])'

# ABLE at q=0 for the 75 kg, 1.75 m subject: the arm hangs, the rod tip (0.10, 0, -0.08) from the
# wrist, links 0.186 H and 0.146 H.
expect_ok "kinematics able q=0" kinematics --robot able --q 0,0,0,0
check_json "able p at q=0 is the hanging rod tip" '
H = 1.75
near(j["p"], [0.10, 0.0, -(0.186 * H + 0.146 * H + 0.08)], 1e-9)
assert len(j["J"]) == 3 and all(len(r) == 4 for r in j["J"]), j["J"]'

# Bad input: one clear line on stderr, non-zero exit.
expect_error "emu with two angles" kinematics --robot emu --q 0,0
expect_error "able with three angles" kinematics --robot able --q 0,0,0
expect_error "non-number angles" kinematics --robot emu --q a,b,c
expect_error "half a number" kinematics --robot emu --q 0,0.5x,0
expect_error "out of limit q2 = 100 deg" kinematics --robot emu --q 0,0,100 --deg
expect_error "out of limit able" kinematics --robot able --q 0,0,0,3
expect_error "unknown robot" kinematics --robot foo --q 0,0,0

# Benchmark, short.
expect_ok "bench sim json" bench sim --json --steps 2000
check_json "bench sim prints its keys" '
for key in ("scene", "steps", "bare_us_per_step", "plant_us_per_step", "ratio"):
    assert key in j, key
assert j["steps"] == 2000, j
assert j["scene"] == "scene_able_arm.xml", j
assert j["bare_us_per_step"] > 0 and j["plant_us_per_step"] > 0, j
assert abs(j["ratio"] - j["plant_us_per_step"] / j["bare_us_per_step"]) < 1e-9 * j["ratio"], j'
python3 -c 'import json, sys; j = json.load(open(sys.argv[1])); print("     bench: %s, ratio %.3f" % (j["scene"], j["ratio"]))' "$tmp/out" 2>/dev/null

finish
