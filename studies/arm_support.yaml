# The validation of arm-weight support on the EMU (seed 004, section IV) in simulation. See
# include/armrehab/protocol/arm_support_study.hpp and docs/arm_support.md.
study: arm_support
description: >
  The subject's arm on the EMU with arm-weight support: 20 static postures held at 0, 50 and 100 %
  support (the shoulder and elbow torques the subject must produce), and reaches of a weak subject
  with the support off and on.
seed: 8
subjects:
  count: 2
  seed: 12
  body_mass: {mean: 75, sd: 8, min: 55, max: 95}
  height: {mean: 1.75, sd: 0.06, min: 1.60, max: 1.90}
  motor_noise: {mean: 0.03, sd: 0.01, min: 0.01, max: 0.06}
hold:
  levels: [0.0, 0.5, 1.0]
  # The grid of postures: 2 x 5 x 2 = 20 [deg]; internal rotation the same for all.
  abduction_deg: [0, 30]
  flexion_deg: [0, 15, 30, 45, 60]
  elbow_deg: [60, 100]
  rotation_deg: 0
  hold_time: 3.0          # the level ramps at 0.5 / s: full after 2 s
  measure_window: 0.5     # the last 0.5 s is averaged
  stiffness: 150          # the subject's postural stiffness while holding still [N m/rad]
  damping: 8
reach:
  levels: [0.0, 0.5]
  repetitions: 2
  gravity_fraction: 0.5   # the weak subject's feed-forward carries half their arm
# The subject's shoulder (docs/models.md): rhythm moves the GH centre on the scapulohumeral rhythm
# (de Groot & Brand 2001) and the arm-support law follows it (control/arm_support.hpp); fixed keeps
# the earlier concentric shoulder.
subject:
  # The reaching subject (docs/subjects.md), as in the transparency study. The holds use the
  # posture subject of `hold` and only this block's shoulder.
  stiffness: [20, 20, 10, 10]
  damping: [2.0, 2.0, 1.0, 1.0]
  delay: 0.05
  reflex_fraction: 0.5
  noise_tau: 0.03
  # The physiological additions (issue 12): trial-by-trial adaptation carried over the reaches,
  # and the online correction from delayed vision with a per-trial planning error. `adaptation:
  # none`, `visual_gain: 0` and `plan_noise: 0` give back the subject the law was first validated
  # with (docs/arm_support.md).
  adaptation: two_state
  adaptation_rates: {a_fast: 0.92, b_fast: 0.03, a_slow: 0.996, b_slow: 0.004, a_single: 0.99, b_single: 0.013}
  visual_delay: 0.1
  visual_gain: 50
  plan_noise: 0.004
  shoulder: rhythm
  clavicle_length: 0.15
  rhythm_scale: 1.0
# One-at-a-time sensitivity of the claims (armrehab study arm-support --sensitivity): each new
# parameter of the subject at the ends of its published range (protocol::reaching_subject_ranges(),
# docs/subjects.md and docs/models.md).
sensitivity:
  subjects: 2
  parameters:
    - {key: subject.adaptation_rates.a_fast, low: 0.59, high: 0.92, source: "Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179"}
    - {key: subject.adaptation_rates.b_fast, low: 0.03, high: 0.21, source: "Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179"}
    - {key: subject.adaptation_rates.a_slow, low: 0.992, high: 0.996, source: "Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179"}
    - {key: subject.adaptation_rates.b_slow, low: 0.004, high: 0.02, source: "Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179"}
    - {key: subject.visual_delay, low: 0.09, high: 0.12, source: "Cross, Cluff, Takei & Scott 2019, J Neurosci"}
    - {key: subject.visual_gain, low: 25, high: 75, source: "chosen (docs/subjects.md): no published gain in N/m was read; stable range"}
    - {key: subject.plan_noise, low: 0.002, high: 0.008, source: "van Beers, Haggard & Wolpert 2004, J Neurophysiol 91:1050; Gordon, Ghilardi & Ghez 1994, Exp Brain Res 99:97"}
    - {key: subject.clavicle_length, low: 0.13, high: 0.17, source: "clavicle length range assumed around the leads' 0.155 m and MoBL-ARMS's 0.14 m (docs/models.md)"}
    - {key: subject.rhythm_scale, low: 0.84, high: 1.12, source: "GH-to-scapula ratio 2:1 (Inman et al. 1944) to 5:4 (Poppen & Walker 1976)"}
