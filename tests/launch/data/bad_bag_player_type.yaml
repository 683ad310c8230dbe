launch:
  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - node:
      name: player
      executable: bag_player
      params: {input: run.mcap}
      writes: {cam0/rgbd: holo/MaskFrame}
  - node: {name: sink, executable: launch_test_rgbd_sink, remap: ["rgbd:=cam0/rgbd"]}
