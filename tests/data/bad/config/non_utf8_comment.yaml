# Bad: a comment in Latin-1 (café): ROS 2 rejects the whole file.
phri_controller:
  ros__parameters:
    human:
      mass: 0.1
