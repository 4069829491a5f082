# The error-signal comparison of seed 000 (Proietti et al.): AAN on the ABLE, 40 trials per
# strategy. See include/armrehab/protocol/aan_study.hpp and docs/aan.md for every choice.
study: aan_comparison
description: >
  Assist-as-needed control on the ABLE with five virtual subjects: three error signals (EEB, JBJ,
  SJB) driving the trial-by-trial adaptation of the PD gains, over the paper's 40-trial protocol.
seed: 21
subjects:
  count: 5
  seed: 9
  body_mass: {mean: 70, sd: 9, min: 50, max: 95}
  height: {mean: 1.74, sd: 0.07, min: 1.58, max: 1.90}
  motor_noise: {mean: 0.06, sd: 0.02, min: 0.02, max: 0.12}
strategies: [EEB, JBJ, SJB]
trials: 40
trial_duration: 10.0
timestep: 0.0002
misalignment: [0.0, 0.0, 0.02]
gains: {kp_init: 200, kp_min: 0, kp_max: 300, kd_min: 0, kd_max: 10, gamma: 8, xi: 0.1, blend_weight: 0.5}
beta: {rule: calibrated, fraction: 2.0}
phases: {relaxed: [26, 30], zero_gains_after: 35, new_coordination: [36, 40]}
task:
  block_center: [0.40, -0.05, -0.20]
  block_size: 0.25
  swivel_deg: 20
  new_swivel_deg: 30
  segment_time: 2.5
subject:
  effort: 1.0
  stiffness: [25, 25, 12, 15]
  damping: [2.5, 2.5, 1.2, 1.5]
  delay: 0.04
  reflex_fraction: 0.5
  noise_tau: 0.03
  relaxed_effort: 0.2
  relaxed_scale: 0.1
