# Bad: no key applies to the node phri_controller (ROS 2 would give it nothing).
controller:
  ros__parameters:
    human:
      mass: 0.1
/robot1/phri_controller:
  ros__parameters:
    human:
      mass: 0.1
