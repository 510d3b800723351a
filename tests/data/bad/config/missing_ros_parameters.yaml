# Bad: no ros__parameters under the node.
phri_controller:
  human:
    mass: 0.1
