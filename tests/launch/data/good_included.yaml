launch:
  - arg: {name: topic}
  - topic: {name: $(var topic), type: holo/Blob, slot_size: 64KiB, slots: 4}
  - node:
      name: subscriber
      executable: demo_subscriber
      remap: ["in:=$(var topic)"]
