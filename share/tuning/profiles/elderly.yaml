# Tuning profile: an older adult (share/operators/elderly.yaml: 0.3 m/s, 30 N push, 0.25 s lag).
# The paper: elderly or handicapped users need less effort. So the search minimises mostly the
# comfort cost (force, impulse, energy, jerk; comfort_share 0.8) and allows at most 10 % more
# control error than the paper's gains (an epsilon-constraint), never a collision, and a lower
# speed limit than the robot's. The plant is varied with a payload (phi1, phi2 x 2.5, as heavy as
# share/scenarios/open_floor_load.yaml): tuned on the empty robot only, the search weakens K_D and
# q_rho to smooth the ride, and those gains track poorly on a loaded robot (eq. 26 fails there;
# measured: error cost 1.9-2.6 x the paper's on the held-out bank). Copy and edit, pass with
# --spec FILE.
name: elderly
description: older adult; less effort, error at most 10 % worse than the paper, 0.5 m/s limit

cost:
  comfort_share: 0.8

constraints:
  max_speed: 0.5            # [m/s] an older person walking behind the robot
  min_clearance_m: 0.03
  max_error_ratio: 1.1

bank:                       # 2 scenarios x 3 people x 2 plants = 12 runs per candidate
  scenarios: [paper_corridor, l_turn]
  operators: [elderly]
  operator_samples: 3
  operator_spread: 0.15
  seed: 1
  generated_runs: 12        # + 12 generated scenes of every family (other instances than
                            # the validation and test banks'), so the gains are tried on the
                            # kinds of scene they will meet

held_out:
  scenarios: [door, open_floor_load]
  operators: [elderly]
  operator_samples: 3
  include_nominal: false
  operator_spread: 0.15
  seed: 101

robustness:
  enabled: true
  payload_factors: [2.5]

optimizer:
  seed: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}

pareto:
  comfort_shares: [0.3]
  evaluations: 20
