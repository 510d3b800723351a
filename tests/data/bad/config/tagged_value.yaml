# Bad: ROS 2 ignores tags, so !!float 1 is the integer 1 to it.
phri_controller:
  ros__parameters:
    human:
      mass: !!float 1
