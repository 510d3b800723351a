# Bad: the node is not phri_controller.
controller:
  ros__parameters:
    human:
      mass: 0.1
