# Bad: laser.min_range must be below laser.max_range.
phri_controller:
  ros__parameters:
    laser:
      min_range: 0.6
      max_range: 0.5
    obstacle:
      d_l: 0.4
