# Bad: K_D has two diagonal entries.
phri_controller:
  ros__parameters:
    dynamic:
      k_d: [2.8, 1.8, 1.0]
