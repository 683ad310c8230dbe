launch:
  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - node: {name: player, executable: bag_player, params: {input: run.mcap}}
  - node: {name: sink, executable: launch_test_rgbd_sink, remap: ["rgbd:=cam0/rgbd"]}
  - node: {name: recorder, executable: bag_recorder, params: {output: x.mcap, topics: [cam1/rgbd]}, reads: [cam1/rgbd: holo/RgbFrame]}
