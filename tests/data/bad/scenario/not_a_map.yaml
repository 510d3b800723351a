# problem: the document is a list, not a map
- name
- duration
