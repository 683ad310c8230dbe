launch:
  - include: {file: no_such_launch.yaml}
