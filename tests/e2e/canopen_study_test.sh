#!/usr/bin/env bash
# Studies over CANopen (docs/canopen.md, "Studies over the bus"): a study's sessions on simulated
# CiA 402 drives (--hardware canopen --bus sim), its store refusing a rerun on other hardware,
# the one-line refusals of a real bus and of bus effects with canopen, and --bus-effects on a
# SimHardware run. About 3 s.
SUITE=canopen_study
source "$(dirname "$0")/lib.sh"

cat >"$tmp/tiny.yaml" <<'YAML'
study: interaction_check
description: one short trial of the ABLE
seed: 11
subjects: {count: 1, seed: 5, body_mass: {mean: 75, sd: 10, min: 50, max: 110}, height: {mean: 1.75, sd: 0.07, min: 1.55, max: 1.95}}
conditions: [able_transparent]
trials: 1
trial_duration: 1.0
YAML

expect_ok "a study runs over simulated drives" study interaction --config "$tmp/tiny.yaml" --db "$tmp/can.db" \
  --json "$tmp/can.json" --quiet --hardware canopen --bus sim
if /usr/bin/python3 - "$tmp/can.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["run"]["trials_done"] == 1 and not j["run"]["errors"], j["run"]
assert j["conditions"]["able_transparent"]["rms_cuff_force"]["mean"] > 0
PY
then pass "one trial done, its cuff force recorded"; else fail "one trial done over the bus"; fi

expect_error "its store refuses a rerun on SimHardware" study interaction --config "$tmp/tiny.yaml" \
  --db "$tmp/can.db" --quiet
if grep -q "holds sessions run on hardware canopen, bus sim; this run is on sim" "$tmp/err"; then
  pass "the refusal names both hardware"
else
  fail "the refusal names both hardware" "$(cat "$tmp/err")"
fi
expect_ok "the same hardware resumes it" study interaction --config "$tmp/tiny.yaml" --db "$tmp/can.db" --quiet \
  --hardware canopen

expect_error "a real bus is refused for a study" study transparency --subjects 1 --db "$tmp/t.db" --quiet \
  --hardware canopen --bus can0
expect_error "bus effects are refused with canopen" study arm-support --subjects 1 --db "$tmp/a.db" --quiet \
  --hardware canopen --bus-effects rate
expect_error "an unknown bus effect is one line" study force-field --subjects 1 --db "$tmp/f.db" --quiet \
  --bus-effects rate,jitter
expect_error "the sweep refuses a real bus too" sweep "$(dirname "$0")/../../studies/sweeps/tiny_aan.yaml" \
  --db "$tmp/sw.db" --list --hardware canopen --bus can0

expect_json "SimHardware with the bus's rate and delay runs the EMU at 1 kHz" '
assert j["inner_rate_hz"] == 1000, j["inner_rate_hz"]
assert j["hardware"] == "sim" and j["bus_effects"] == "rate,delay", j
assert j["final_state"] == "enabled", j["final_state"]' \
  run --robot emu --controller transparent --duration 0.2 --bus-effects delay,rate
finish
