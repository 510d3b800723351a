# Bad: an integer literal for a double (rclcpp rejects it).
phri_controller:
  ros__parameters:
    human:
      damping: 1
