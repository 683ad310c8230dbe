# Valid for --check; the launcher refuses it at start: 1024 slots of 1 GiB exceed free /dev/shm.
launch:
  - topic: {name: t/huge, type: holo/Blob, slot_size: 1GiB, slots: 1024}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/huge"]}
