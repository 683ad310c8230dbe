# 1024 slots of 1 GiB: more than any /dev/shm holds, so `--check` refuses it (and the launcher,
# which runs the same checks before it creates a ring).
launch:
  - topic: {name: t/huge, type: holo/Blob, slot_size: 1GiB, slots: 1024}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/huge"]}
