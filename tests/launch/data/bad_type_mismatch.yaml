launch:
  - topic: {name: t/pattern, type: holo/MaskFrame, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"]}
