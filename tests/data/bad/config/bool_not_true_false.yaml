# Bad: yes is a bool to ROS 2 but a string to YAML 1.2: write true.
phri_controller:
  ros__parameters:
    dynamic:
      enabled: yes
