launch:
  - arg: {name: eyes, default: "false"}
  - arg: {name: relay, default: "1"}
  - include: {file: inc/side.yaml, args: {index: "0", eyes: "$(var eyes)"}}
  - include: {file: inc/side.yaml, args: {index: "1", eyes: "$(var eyes)"}, unless: $(var eyes)}
  - include: {file: inc/missing.yaml, if: "0"}
  - topic: {name: demo/pattern, type: holo/Blob, slot_size: 64KiB, if: true}
  - topic: {name: demo/relayed, type: holo/Blob, slot_size: 64KiB, if: $(var relay)}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=demo/pattern"], unless: "false"}
  - node: {name: relay, executable: demo_relay, remap: ["in:=demo/pattern", "out:=demo/relayed"], if: $(var relay)}
  - node: {name: sub, executable: demo_subscriber, remap: ["in:=demo/relayed"], if: $(var relay)}
  - node: {name: sub, executable: demo_subscriber, remap: ["in:=demo/pattern"], unless: $(var relay)}
#@file inc/side.yaml
launch:
  - arg: {name: index}
  - arg: {name: eyes, default: "true"}
  - topic: {name: eye/$(var index), type: holo/Blob, slot_size: 4KiB, expect_writer: $(var eyes)}
  - node: {name: eye_pub$(var index), executable: demo_publisher, remap: ["out:=eye/$(var index)"], if: $(var eyes)}
  - node: {name: eye_sub$(var index), executable: demo_subscriber, remap: ["in:=eye/$(var index)"]}
