#!/usr/bin/env bash
# armrehab bench floor: the plant-step count against its closed form (ABLE trials: duration / dt
# steps each), the floor and ratio arithmetic, the profile's entries, and one-line errors.
SUITE=floor
source "$(dirname "$0")/lib.sh"

cat > "$tmp/s.yaml" <<'YAML'
study: floor_check
description: bench floor's end-to-end test
seed: 2
subjects: [{name: A, body_mass: 70, height: 1.7}, {name: B, body_mass: 85, height: 1.82}]
conditions: [able_transparent]
trials: 2
trial_duration: 0.5
YAML

expect_ok "bench floor runs a small study" bench floor --study interaction --config "$tmp/s.yaml" --workers 2 --json
check_json "4 ABLE trials of 0.5 s at dt 1e-4 s are 20000 plant steps" \
  'assert j["trials"] == 4 and j["plant_steps"] == 20000, (j["trials"], j["plant_steps"])'
check_json "only the ABLE + arm scene ran" 'assert list(j["scenes"]) == ["scene_able_arm.xml"], j["scenes"]'
check_json "floor_s = plant_steps x bare_us_per_step / workers, ratio = wall / floor" '
assert j["workers"] == 2
assert abs(j["floor_s"] - j["plant_steps"] * j["bare_us_per_step"] * 1e-6 / 2) < 1e-9 * j["floor_s"]
assert abs(j["ratio"] - j["wall_s"] / j["floor_s"]) < 1e-9 * j["ratio"]
assert j["bare_us_per_step"] > 0'
check_json "the profile has every entry and the busy time adds up" '
p = j["profile_worker_s"]
assert set(p) == {"physics_bare", "physics_in_study_excess", "plant_models", "subject", "subject_setup",
                  "compile", "store", "executive_and_rest", "idle"}, p
# Measured entries are non-negative; the in-study excess is a difference of two measurements. The
# MuJoCo, plant and subject times are extrapolated from one step in 63, so one timed step that the
# machine preempts moves them, and with them the residual executive_and_rest, by 63 times its
# delay: in a tiny run on a loaded machine the residual can have either sign, and is not checked.
assert all(v >= 0 for k, v in p.items() if k not in ("idle", "executive_and_rest", "physics_in_study_excess")), p
assert p["plant_models"] > 0, p
total = sum(p.values())
assert abs(total - j["wall_s"] * j["workers"]) < 1e-6 * total + 1e-6, (total, j["wall_s"])'
check_json "the bare step on as many threads as workers, and alone; the step timed in the study" '
n, wk, p = j["plant_steps"], j["workers"], j["profile_worker_s"]
assert j["bare_threads"] == wk == 2, j
assert j["bare_alone_us_per_step"] > 0 and j["in_study_us_per_step"] > 0, j
assert abs(j["ratio_alone"] - j["wall_s"] * wk / (n * j["bare_alone_us_per_step"] * 1e-6)) < 1e-9 * j["ratio_alone"]
mj = n * j["in_study_us_per_step"] * 1e-6
assert abs(mj - (p["physics_bare"] + p["physics_in_study_excess"])) < 1e-9 * mj, (mj, p)
assert abs(j["ratio_in_study"] - j["wall_s"] * wk / mj) < 1e-9 * j["ratio_in_study"]
models = mj + p["plant_models"] + p["subject"] + p["subject_setup"]
assert abs(j["ratio_models_only"] - models / p["physics_bare"]) < 1e-9 * j["ratio_models_only"]
for s in j["scenes"].values(): assert s["bare_alone_us_per_step"] > 0, s'
check_json "each distinct model compiled once: 2 subjects x 3 models" \
  'assert j["model_cache"]["misses"] == 6 and j["model_cache"]["hits"] == 4 * 3 - 6, j["model_cache"]'
expect_error "unknown study is one error line" bench floor --study nosuch --json
expect_error "too few bare steps is one error line" bench floor --study interaction --config "$tmp/s.yaml" --bare-steps 5000
finish
