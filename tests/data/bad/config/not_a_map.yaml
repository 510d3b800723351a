# Bad: a list, not a map.
- phri_controller
