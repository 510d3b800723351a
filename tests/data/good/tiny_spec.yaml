# The smallest tuning spec the CLI and MPI tests tune with: one door scene, one person, 36
# evaluations. tests/cli/tune_cli_test.cc uses it as it is; tests/mpi/mpi_test.sh derives its
# variants from it (a validation stage, several local starts, another bank).
name: tiny
variables:
  human.mass: free
  human.damping: free
  kinematic.k_rho: free
only_listed_variables: true
cost: {comfort_share: 0.7}
bank: {scenarios: [door], operators: [healthy], operator_samples: 1}
validation: {runs: 0}
optimizer:
  threads: 1
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 24}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 12}
