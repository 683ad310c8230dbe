launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 2 parsecs}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"]}
