# Bad: two YAML documents.
phri_controller:
  ros__parameters:
    sample_time: 0.1
---
phri_controller:
  ros__parameters:
    sample_time: 0.2
