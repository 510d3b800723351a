# bench/scaling_spec.yaml with a local stage of 4 starts in lock-step (docs/performance.md).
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
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 16, starts: 4}
