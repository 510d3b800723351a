# Tuning profile: a visually impaired user, who relies on the robot to keep away from obstacles
# (the paper: "particularly useful in tasks with visually impaired people"). The obstacle field's
# parameters are free as well (d_L, sigma, D_N, k_psi), a larger clearance is required, and the
# bank is the obstacle-rich scenarios. The person (share/operators/visually_impaired.yaml) walks
# a little slower and points the bar less precisely. Copy and edit, pass with --spec FILE.
name: visually_impaired
description: visually impaired user; obstacle avoidance tuned too, twice the default clearance

variables:
  obstacle.d_l: free
  obstacle.sigma_deg: free
  obstacle.d_n: free
  obstacle.k_psi: free

cost:
  comfort_share: 0.5

constraints:
  max_speed: 0.6
  min_clearance_m: 0.06     # [m] twice the default berth; the paper's gains come to 0.04 m of
                            # the bin the person steers into (paper_corridor). 0.10 m was not
                            # reached by any candidate within the default budget.

bank:
  scenarios: [cluttered, paper_corridor]
  operators: [visually_impaired]
  operator_samples: 3
  operator_spread: 0.15
  seed: 1
  generated_runs: 12        # + 12 generated scenes of every family (other instances than
                            # the validation and test banks'), so the gains are tried on the
                            # kinds of scene they will meet

held_out:
  scenarios: [door, l_turn]
  operators: [visually_impaired]
  operator_samples: 3
  include_nominal: false
  operator_spread: 0.15
  seed: 101

optimizer:
  seed: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 140}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}
