launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - nodes: {name: publisher, executable: demo_publisher}
