# A real graph recorded both ways: camera_driver (a synthetic exhibit's camera, live rendering)
# -> two lockstep bag_recorders, one x-holo, one ros2. Run by bag.ros2_graph
# (check_ros2_graph.py, which passes the outputs, an absolute exhibit path and a unique prefix);
# by hand:
#   holo launch tests/bag/ros2_graph.yaml xholo:=/tmp/g.mcap ros2:=/tmp/g_ros2.mcap
# The camera ends after its frames and, with on_exit: shutdown, ends the launch.
launch:
  - arg: {name: exhibit, default: "configs/exhibits/gallery.yaml", description: "exhibit YAML"}
  - arg: {name: camera, default: "2", description: "camera index"}
  - arg: {name: frames, default: "4", description: "exhibit frames after one background frame"}
  - arg: {name: xholo, description: "the x-holo bag to write"}
  - arg: {name: ros2, description: "the ros2-profile bag to write"}

  - topic: {name: g/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}

  - node:
      name: rec_xholo
      executable: bag_recorder
      lockstep: true
      params: {output: $(var xholo), topics: [g/rgbd], compression: lz4}
      reads: {g/rgbd: holo/RgbdFrame}

  - node:
      name: rec_ros2
      executable: bag_recorder
      lockstep: true
      params: {output: $(var ros2), topics: [g/rgbd], compression: lz4, profile: ros2}
      reads: {g/rgbd: holo/RgbdFrame}

  - node:
      name: camera
      executable: camera_driver
      on_exit: shutdown
      params:
        backend: synthetic
        camera_index: $(var camera)
        rate_hz: 30
        synthetic:
          exhibit: $(var exhibit)
          mode: live
          threads: 1
          start_frame: 40
          frames: $(var frames)
          background_frames: 1
          loop: false
      remap: ["rgbd:=g/rgbd"]
