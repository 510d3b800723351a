# The tuning the scaling model was measured on (docs/performance.md, "Scaling over ranks"):
# 3 free gains, every scenario of share/scenarios (20 to 120 s of simulated time) with two
# people each, DIRECT-L then BOBYQA. bench/scaling_starts.yaml is the same with `starts: 4`.
name: scaling
variables:
  human.mass: free
  human.damping: free
  kinematic.k_rho: free
only_listed_variables: true
bank: {scenarios: [door, cluttered, l_turn, paper_corridor], operators: [healthy], operator_samples: 2}
validation: {runs: 0}
optimizer:
  threads: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 24}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 16}
