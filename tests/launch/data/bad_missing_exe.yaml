launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisherr, remap: ["out:=t/pattern"]}
