# Bad: only ros__parameters may sit under the node.
phri_controller:
  ros__parameters:
    human:
      mass: 0.1
  parameters:
    human:
      mass: 0.1
