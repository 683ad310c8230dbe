launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: pub_a, executable: demo_publisher, remap: ["out:=t/pattern"]}
  - node: {name: pub_b, executable: demo_publisher, remap: ["out:=t/pattern"]}
