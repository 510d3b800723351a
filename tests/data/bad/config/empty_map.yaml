# Bad: ROS 2 rejects an empty map.
phri_controller:
  ros__parameters:
    human: {}
