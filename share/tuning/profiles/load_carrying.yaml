# Tuning profile: carrying loads (the paper: "enhancing activities such as carrying loads"). The
# plant is varied with payload factors (phi1, phi2 x 1.5 and x 2.5) and the terms are aggregated
# as mean + 1 sigma over the runs, so the gains work with and without the load. With an
# identification report next to the robot file, set robustness.phi_samples > 0 to also sample phi
# from its covariance. Copy and edit, pass with --spec FILE.
name: load_carrying
description: healthy adult pushing a loaded robot; robust to payload (mean + 1 sigma)

cost:
  comfort_share: 0.6
  aggregation: mean_plus_kappa_std
  kappa: 1.0

constraints:
  max_speed: 0.7
  min_clearance_m: 0.03

bank:                       # open_floor_load has its own loaded plant; l_turn x 3 payloads
  scenarios: [open_floor_load, l_turn]
  operators: [healthy]
  operator_samples: 2
  operator_spread: 0.15
  seed: 1
  generated_runs: 12        # + 12 generated scenes of every family (other instances than
                            # the validation and test banks'), so the gains are tried on the
                            # kinds of scene they will meet

held_out:
  scenarios: [door, paper_corridor]
  operators: [healthy]
  operator_samples: 2
  include_nominal: false
  operator_spread: 0.15
  seed: 101

robustness:
  enabled: true
  phi_samples: 0
  payload_factors: [1.5, 2.5]
  seed: 7

optimizer:
  seed: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}
