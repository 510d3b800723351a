# Bad: a leading 0 is octal to ROS 2: 010 is 8, not 10.
phri_controller:
  ros__parameters:
    laser:
      num_beams: 010
