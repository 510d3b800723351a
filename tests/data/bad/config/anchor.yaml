# Bad: ROS 2 rejects anchors.
phri_controller:
  ros__parameters:
    human:
      mass: &m 0.1
