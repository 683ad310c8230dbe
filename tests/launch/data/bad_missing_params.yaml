launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node:
      name: publisher
      executable: demo_publisher
      params_file: params/no_such_file.yaml
      remap: ["out:=t/pattern"]
