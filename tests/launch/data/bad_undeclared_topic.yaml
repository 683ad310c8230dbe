launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"]}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/patern"]}
