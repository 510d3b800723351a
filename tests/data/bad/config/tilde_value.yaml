# Bad: ~ is the string "~" to ROS 2, not a number.
phri_controller:
  ros__parameters:
    human:
      mass: ~
