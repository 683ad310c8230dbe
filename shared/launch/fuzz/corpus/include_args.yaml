launch:
  - arg: {name: rate, default: "30"}
  - include: {file: inc/cam.yaml, args: {index: "0", rate: "$(var rate)"}}
  - include: {file: inc/cam.yaml, args: {index: "1", rate: "$(var rate)"}}
  - topic: {name: demo/pattern, type: holo/Blob, slot_size: 64KiB, slots: 6}
  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: $(var rate), nested: {a: [1, 2, "$(env HOME /tmp)"]}}
      remap: ["out:=demo/pattern"]
      respawn: true
      respawn_delay_s: 0.5
  - node: {name: sub, executable: demo_subscriber, remap: {in: demo/pattern}, lockstep: true, timing_topic: timing/sub}
  - topic: {name: timing/sub, type: holo/NodeTiming, slot_size: 4KiB}
#@file inc/cam.yaml
launch:
  - arg: {name: index}
  - arg: {name: rate, default: "10"}
  - topic: {name: cam$(var index)/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - node:
      name: player$(var index)
      executable: bag_player
      params: {input: "$(dirname)/run$(var index).mcap", rate: $(var rate)}
      writes: [cam$(var index)/rgbd: holo/RgbdFrame]
      on_exit: shutdown
  - node:
      name: recorder$(var index)
      executable: bag_recorder
      params: {output: /tmp/x.mcap, topics: [cam$(var index)/rgbd]}
      reads: {cam$(var index)/rgbd: holo/RgbdFrame}
