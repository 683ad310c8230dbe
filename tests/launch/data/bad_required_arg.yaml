launch:
  - arg: {name: topic}
  - topic: {name: $(var topic), type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=$(var topic)"]}
