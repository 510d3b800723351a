# Tuning profile: a healthy adult. The paper: "healthy users can favour navigation performance".
# So the search minimises mostly the control error (comfort_share 0.2) and holds comfort to at
# most 10 % worse than the paper's gains (an epsilon-constraint). Copy this file to make your own
# and pass it with `phri tune --spec FILE` (it is read over share/tuning/default.yaml, so only
# the keys that differ need to be here).
name: healthy
description: healthy adult; favour low control error, comfort at most 10 % worse than the paper

cost:
  comfort_share: 0.2

constraints:
  max_speed: 0.7            # [m/s] the Pioneer 3AT's limit
  min_clearance_m: 0.03
  max_comfort_ratio: 1.1

bank:                       # 2 scenarios x 3 people = 6 runs per candidate
  scenarios: [paper_corridor, l_turn]
  operators: [healthy]
  operator_samples: 3       # the healthy profile as written + 2 people sampled around it
  operator_spread: 0.15
  seed: 1
  generated_runs: 12        # + 12 generated scenes of every family (other instances than
                            # the validation and test banks'), so the gains are tried on the
                            # kinds of scene they will meet

held_out:                   # never seen by the optimiser: other scenarios, other people
  scenarios: [door, cluttered]
  operators: [healthy]
  operator_samples: 3
  include_nominal: false
  operator_spread: 0.15
  seed: 101

optimizer:
  seed: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}

pareto:
  comfort_shares: [0.6]
  evaluations: 20
