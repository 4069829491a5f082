# Interaction check: every subject in every robot and controller mode, holding a posture and
# swinging the shoulder slowly. See include/armrehab/protocol/interaction_study.hpp.
study: interaction_check
description: >
  Virtual subjects strapped into the ABLE (two cuffs) and attached to the EMU (wrist splint),
  in transparent and joint-impedance modes; cuff forces, torque use and safety events.
seed: 11
subjects:
  count: 5
  seed: 5
  body_mass: {mean: 75, sd: 10, min: 50, max: 110}
  height: {mean: 1.75, sd: 0.07, min: 1.55, max: 1.95}
conditions: [emu_transparent, able_transparent, able_joint_impedance]
trials: 4
trial_duration: 4.0
