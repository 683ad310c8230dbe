launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/pattern"]}
