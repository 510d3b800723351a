# Bad: a leading 0: ROS 2 reads 0181 as the double 181.0 (not octal), so an int parameter fails.
phri_controller:
  ros__parameters:
    laser:
      num_beams: 0181
