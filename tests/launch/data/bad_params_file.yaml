# Valid for --check (the params file exists); the node itself rejects the params at start.
launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node:
      name: publisher
      executable: demo_publisher
      params_file: params/bad_publisher.yaml
      remap: ["out:=t/pattern"]
      respawn: true
      respawn_delay_s: 0.05
