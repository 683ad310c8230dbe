launch:
  - arg: {name: on, default: "yes"}
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"], if: $(var on)}
  - node: {name: listener, executable: demo_subscriber, remap: ["in:=t/pattern"], if: true, unless: false}
  - topic: {name: t/other, type: holo/Blob, slot_size: 64KiB, unless: [true]}
  - include: {file: good_included.yaml, args: {topic: t/x}, if: True}
  - topic: {name: t/eye, type: holo/Blob, slot_size: 64KiB, expect_writer: maybe}
