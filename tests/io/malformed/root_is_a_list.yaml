# malformed: the document is a list
# expect-key: 
# expect-line: 5
# expect-message: expected a YAML map
- schema: railcosim.case/1
- name: x
