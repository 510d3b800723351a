# Bad: not YAML (an unclosed flow sequence).
phri_controller:
  ros__parameters:
    dynamic:
      k_d: [2.8, 1.8
