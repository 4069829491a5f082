study: workspace_load_tiny
description: a tiny workspace-load study for the end-to-end test
seed: 2
cohorts: [healthy, severe]
subjects_per_cohort: 1
cohort_seed: 5
supports: [1.0, 0.0]
directions: 4
reach: {start_deg: [30, 45, 0, 90], edge_fraction: 0.95, max_distance: 0.3, onset: 0.2, movement_time: 1.0, hold_time: 0.2}
subject: {shoulder: rhythm, clavicle_length: 0.15, rhythm_scale: 1.0}
