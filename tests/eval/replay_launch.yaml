# The recorded-bag replay of the eval regression test (tests/eval/replay_test.cpp): four camera
# drivers replay the cameras of a recorded session (tests/data/replay/session.mcap) byte for byte,
# then the real foreground nodes and the pipeline's reflection back end (launch/include/
# reflection_back_end.yaml), every node in lockstep. Re-record: scripts/eval/record_replay_session.sh.
#   holo launch tests/eval/replay_launch.yaml bag:=tests/data/replay/session.mcap
launch:
  - arg: {name: bag, default: "$(dirname)/../data/replay/session.mcap"}
  - arg: {name: exhibit, default: "$(dirname)/../data/replay/exhibit.yaml"}
  - arg: {name: method, default: "ours"}
  - arg: {name: view_size, default: "0"}
  - arg: {name: lockstep, default: "true"}
  - arg: {name: threads, default: "2"}

  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 1MiB}
  - topic: {name: cam1/rgbd, type: holo/RgbdFrame, slot_size: 1MiB}
  - topic: {name: cam2/rgbd, type: holo/RgbdFrame, slot_size: 1MiB}
  - topic: {name: cam3/rgbd, type: holo/RgbdFrame, slot_size: 1MiB}
  - topic: {name: cam0/mask, type: holo/MaskFrame, slot_size: 1MiB}
  - topic: {name: cam1/mask, type: holo/MaskFrame, slot_size: 1MiB}
  - topic: {name: cam2/mask, type: holo/MaskFrame, slot_size: 1MiB}
  - topic: {name: cam3/mask, type: holo/MaskFrame, slot_size: 1MiB}
  - topic: {name: cam0/fg, type: holo/ForegroundFrame, slot_size: 1MiB}
  - topic: {name: cam1/fg, type: holo/ForegroundFrame, slot_size: 1MiB}
  - topic: {name: cam2/fg, type: holo/ForegroundFrame, slot_size: 1MiB}
  - topic: {name: cam3/fg, type: holo/ForegroundFrame, slot_size: 1MiB}
  - topic: {name: eye/0, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/1, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/2, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/3, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: timing/camera_driver0, type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/temporal_depth_filter0, type: holo/NodeTiming, slot_size: 4KiB}


  # The launcher starts nodes in file order: the back end and the foreground nodes first, the
  # camera drivers last, so every reader is attached before the first frame is published.
  - include: {file: ../../launch/include/reflection_back_end.yaml, args: {exhibit: "$(var exhibit)", lockstep: "$(var lockstep)", method: "$(var method)", view_size: "$(var view_size)", merge_deadline_ms: "5000", threads: "$(var threads)", views_slot: "2MiB", display_slot: "2MiB"}}

  - node: {name: background_subtractor0, executable: background_subtractor, remap: ["rgbd:=cam0/rgbd", "mask:=cam0/mask"], lockstep: $(var lockstep)}
  - node: {name: background_subtractor1, executable: background_subtractor, remap: ["rgbd:=cam1/rgbd", "mask:=cam1/mask"], lockstep: $(var lockstep)}
  - node: {name: background_subtractor2, executable: background_subtractor, remap: ["rgbd:=cam2/rgbd", "mask:=cam2/mask"], lockstep: $(var lockstep)}
  - node: {name: background_subtractor3, executable: background_subtractor, remap: ["rgbd:=cam3/rgbd", "mask:=cam3/mask"], lockstep: $(var lockstep)}
  - node: {name: temporal_depth_filter0, executable: temporal_depth_filter, remap: ["mask:=cam0/mask", "foreground:=cam0/fg"], lockstep: $(var lockstep), timing_topic: timing/temporal_depth_filter0}
  - node: {name: temporal_depth_filter1, executable: temporal_depth_filter, remap: ["mask:=cam1/mask", "foreground:=cam1/fg"], lockstep: $(var lockstep)}
  - node: {name: temporal_depth_filter2, executable: temporal_depth_filter, remap: ["mask:=cam2/mask", "foreground:=cam2/fg"], lockstep: $(var lockstep)}
  - node: {name: temporal_depth_filter3, executable: temporal_depth_filter, remap: ["mask:=cam3/mask", "foreground:=cam3/fg"], lockstep: $(var lockstep)}
  # No eye trackers: the views stay at the exhibit's eyes (eye_tracking false), and eye/<k> stays
  # declared above because the tracer opens its eye ports at start-up.

  # Sources last.
  - node: {name: camera_driver0, executable: camera_driver, remap: ["rgbd:=cam0/rgbd"], timing_topic: timing/camera_driver0,
           params: {backend: bag, camera_index: 0, rate_hz: 1000, bag: {path: "$(var bag)", topic: cam0/rgbd, loop: false, realtime: false}}}
  - node: {name: camera_driver1, executable: camera_driver, remap: ["rgbd:=cam1/rgbd"],
           params: {backend: bag, camera_index: 1, rate_hz: 1000, bag: {path: "$(var bag)", topic: cam1/rgbd, loop: false, realtime: false}}}
  - node: {name: camera_driver2, executable: camera_driver, remap: ["rgbd:=cam2/rgbd"],
           params: {backend: bag, camera_index: 2, rate_hz: 1000, bag: {path: "$(var bag)", topic: cam2/rgbd, loop: false, realtime: false}}}
  - node: {name: camera_driver3, executable: camera_driver, remap: ["rgbd:=cam3/rgbd"],
           params: {backend: bag, camera_index: 3, rate_hz: 1000, bag: {path: "$(var bag)", topic: cam3/rgbd, loop: false, realtime: false}}}
