# Bad: sample_time must be below sensors.stale_timeout (0.3 s in the base).
phri_controller:
  ros__parameters:
    sample_time: 0.5
