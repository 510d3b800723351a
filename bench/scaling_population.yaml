# bench/scaling_spec.yaml with a DE global stage of 16 candidates per generation instead of
# DIRECT-L (docs/performance.md): rounds of 16 × 8 = 128 runs, the local stage as before.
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
    - {label: global, algorithm: DE, max_evaluations: 48, population: 16}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 16}
