# shm_group names a group that does not exist: a located error in --check.
shm_group: holo-no-such-group-xyz
launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"]}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/pattern"]}
