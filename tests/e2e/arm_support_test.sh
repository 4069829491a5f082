#!/usr/bin/env bash
# End-to-end checks of `armrehab arm-support force|map` and `armrehab workspace`.
# Usage: ARMREHAB=path/to/armrehab bash arm_support_test.sh
SUITE=arm_support
source "$(dirname "$0")/lib.sh"

# expect_error_naming NAME OPTION ARGS...: expect_error, and the message names OPTION.
expect_error_naming() {
  local name=$1 option=$2
  shift 2
  expect_error "$name" "$@"
  if grep -q -- "$option" "$tmp/err"; then
    pass "$name: names $option"
  else
    fail "$name: names $option" "$(head -c 300 "$tmp/err")"
  fi
}

JSON_PRELUDE='
def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a):
    return math.sqrt(sum(x * x for x in a))
import os'

# ---- force -------------------------------------------------------------------------------------

# Upper arm forward, forearm up (tests/control/arm_weight_test.cpp works it by hand):
# tau_sg = (0, -11.00682, 0) N m, F_eq = (-15.765737, 0, 19.853150) N, |F_eq| = 25.351647 N.
expect_json "force: the hand-worked posture" \
  'assert set(j) == {"F_eq", "tau_sg", "norm"}, j
near(j["tau_sg"], [0, -11.00682, 0], 1e-9)
near(j["F_eq"], [-15.765737, 0, 19.853150], 1e-5)
assert abs(j["norm"] - 25.351647) < 1e-5, j
assert abs(j["norm"] - norm(j["F_eq"])) < 1e-12, j' \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.34,0,0.27

# In a vertical plane through S (along (0.8, 0.6, 0)), SW x F_eq = tau_sg; S off the origin.
expect_json "force: SW x F_eq reproduces tau_sg in a vertical plane" \
  'sw = [0.4, 0.3, -0.45]
near(cross(sw, j["F_eq"]), j["tau_sg"], 1e-9)
assert norm(j["tau_sg"]) > 1, j' \
  arm-support force --shoulder 0.1,0.1,0.2 --elbow 0.34,0.28,0 --wrist 0.5,0.4,-0.25 \
  --m-ua 2.1 --m-fa 1.65
expect_json "force: massless arm needs no force" 'near(j["F_eq"], [0, 0, 0]); assert j["norm"] == 0' \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.61,0,0 --m-ua 0 --m-fa 0

expect_error_naming "force: non-number" --wrist \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.34,0,abc
expect_error_naming "force: NaN mass" --m-ua \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.34,0,0.27 --m-ua nan
expect_error_naming "force: NaN coordinate" --shoulder \
  arm-support force --shoulder nan,0,0 --elbow 0.34,0,0 --wrist 0.34,0,0.27
expect_error_naming "force: zero-length upper arm" --elbow \
  arm-support force --shoulder 0.1,0,0 --elbow 0.1,0,0 --wrist 0.34,0,0.27
expect_error_naming "force: zero-length forearm" --wrist \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.34,0,0
expect_error_naming "force: wrist at the shoulder" --wrist \
  arm-support force --shoulder 0,0,0 --elbow 0.3,0,0 --wrist 0.01,0,0
expect_error_naming "force: two coordinates" --elbow \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0 --wrist 0.34,0,0.27
expect_error_naming "force: negative mass" --m-fa \
  arm-support force --shoulder 0,0,0 --elbow 0.34,0,0 --wrist 0.34,0,0.27 --m-fa -1

# ---- map ---------------------------------------------------------------------------------------

expect_json "map: summary, figures and the JSON file" \
  'd = os.path.dirname(j["figures"][0])
assert j["arm"]["l_ua"] == 0.34 and j["arm"]["m_fa"] == 2.2, j["arm"]
near(j["emu_base"], [0.9, 0, -0.25])
near(j["emu_tau_max"], [48.5, 48.5, 48.5])
f = j["f_eq"]
assert f["cells"] > 1000 and 0 <= f["min"] < 1 and 30 < f["max"] < 80, f
assert f["min"] <= f["mean"] <= f["max"], f
assert [r["min_shoulder_wrist"] for r in j["f_eq_by_reach"]] == [0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
maxes = [r["max"] for r in j["f_eq_by_reach"]]
assert maxes == sorted(maxes, reverse=True), maxes
e = j["emu_reached"]
assert 0 < e["f_eq"]["cells"] <= f["cells"], e
assert e["margin_vertical"]["min"] <= e["emu_vertical"]["min"], e
assert "margin_along" in j["emu_reached_nominal"], j
assert len(j["figures"]) == 4, j["figures"]
for p in j["figures"]:
    assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n", p
    for ext in (".svg", ".csv", ".gp"):
        assert os.path.getsize(p[:-4] + ext) > 0, p
assert json.load(open(os.path.join(d, "map.json"))) == j' \
  arm-support map --step 0.02 --out "$tmp/map" --json "$tmp/map/map.json"
echo "     |F_eq| over the plotted region [N]: $(python3 -c 'import json,sys; f=json.load(open(sys.argv[1]))["f_eq"]; print(f["min"], "to", f["max"])' "$tmp/out" 2>/dev/null)"
expect_json "map: no --out, no figures" 'assert j["figures"] == [], j' arm-support map --step 0.03

expect_error_naming "map: zero-length upper arm" --l-ua arm-support map --l-ua 0
expect_error_naming "map: NaN forearm" --l-fa arm-support map --l-fa nan
expect_error_naming "map: non-number step" --step arm-support map --step fine
expect_error_naming "map: NaN mass" --m-fa arm-support map --m-fa NaN

# ---- workspace ---------------------------------------------------------------------------------

expect_json "workspace emu: coverage, sets and force capability" \
  'assert j["robot"] == "emu", j
near(j["robot_origin"], [0.9, 0, -0.25])
assert 0 < j["coverage"] <= j["coverage_in_front"] <= 1, j
for k in ("robot_workspace", "wrist_workspace", "usable"):
    assert j[k]["cells"] > 0 and j[k]["volume"] > 0, (k, j[k])
assert j["usable"]["cells"] <= min(j["robot_workspace"]["cells"], j["wrist_workspace"]["cells"])
for t in ("peak", "nominal"):
    u = j["force"][t]["usable"]
    for k in ("horizontal_min", "horizontal_mean", "horizontal_max", "vertical"):
        assert u[k]["cells"] == j["usable"]["cells"] and u[k]["mean"] > 0, (t, k, u[k])
    assert u["horizontal_min"]["mean"] <= u["horizontal_mean"]["mean"] <= u["horizontal_max"]["mean"]
near(j["force"]["peak"]["tau_max"], [48.5] * 3)
# The force scales with the torque: nominal 0.7 N m x 300/13 against the 48.5 N m peak.
r = j["force"]["nominal"]["usable"]["vertical"]["mean"] / j["force"]["peak"]["usable"]["vertical"]["mean"]
assert abs(r - 0.7 * 300 / 13 / 48.5) < 1e-9, r
assert len(j["paper_box"]) == 3, j
assert len(j["figures"]) == 7, j["figures"]
for p in j["figures"]:
    assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n", p' \
  workspace --robot emu --voxel 0.05 --out "$tmp/ws" --json "$tmp/ws/emu.json"
expect_json "workspace able: inside the arm's reach, no nominal torque" \
  'assert j["robot"] == "able", j
near(j["robot_origin"], [0, 0, 0])
assert j["usable"]["cells"] == j["robot_workspace"]["cells"], j
assert 0 < j["coverage"] < 1, j
assert "nominal" not in j["force"], j
near(j["force"]["peak"]["tau_max"], [18, 18, 13, 13])' \
  workspace --robot able --voxel 0.05 --l-ua 0.3 --l-fa 0.25

expect_error_naming "workspace: unknown robot" --robot workspace --robot kuka
expect_error_naming "workspace: zero-length forearm" --l-fa workspace --robot emu --l-fa 0
expect_error_naming "workspace: non-number" --l-ua workspace --robot emu --l-ua long
expect_error_naming "workspace: NaN voxel" --voxel workspace --robot able --voxel nan

finish
