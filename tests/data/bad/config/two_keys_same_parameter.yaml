# Bad: two node keys apply to phri_controller and both set human.mass (ROS 2 takes one of them).
/**:
  ros__parameters:
    human:
      mass: 0.1
phri_controller:
  ros__parameters:
    human:
      mass: 0.2
