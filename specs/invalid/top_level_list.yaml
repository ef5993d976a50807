# expect: expected a mapping at the top level, got a list
# the top level is a list, not a mapping
- name: x
- system: y
