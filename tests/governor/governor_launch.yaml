# The quality governor's test graph (tests/governor/governor_test.cpp, docs/perf/governor.md): four
# camera drivers loop a recorded session (tests/data/replay/session.mcap, 128x72 cameras) live at
# its recorded 30 Hz, the real foreground nodes and the pipeline's reflection back end
# (launch/include/reflection_back_end.yaml) with the tracer's quality governor on the living-room
# front. Nothing runs in lockstep: a slow node drops frames, as on the exhibit.
#   holo launch tests/governor/governor_launch.yaml frame_budget_ms:=40
launch:
  - arg: {name: bag, default: "$(dirname)/../data/replay/session.mcap"}
  - arg: {name: exhibit, default: "$(dirname)/../data/replay/exhibit.yaml"}
  - arg: {name: view_size, default: "256"}
  - arg: {name: frame_budget_ms, default: "40", description: "the tracer's frame-time budget (0 = governor off)"}
  - arg: {name: governor_front, default: "$(dirname)/../../configs/exhibits/fronts/living_room_ours.yaml"}
  - arg: {name: render_scale, default: "1", description: "with the governor off: the tracer's fixed knobs"}
  - arg: {name: supersample, default: "1"}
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

  # The back end and the foreground nodes first, the camera drivers last.
  - include: {file: ../../launch/include/reflection_back_end.yaml, args: {exhibit: "$(var exhibit)", view_size: "$(var view_size)", threads: "$(var threads)", merge_deadline_ms: "40", merge_sync: "stamp", views_slot: "4MiB", display_slot: "8MiB", frame_budget_ms: "$(var frame_budget_ms)", governor_front: "$(var governor_front)", render_scale: "$(var render_scale)", supersample: "$(var supersample)"}}

  - node: {name: background_subtractor0, executable: background_subtractor, remap: ["rgbd:=cam0/rgbd", "mask:=cam0/mask"]}
  - node: {name: background_subtractor1, executable: background_subtractor, remap: ["rgbd:=cam1/rgbd", "mask:=cam1/mask"]}
  - node: {name: background_subtractor2, executable: background_subtractor, remap: ["rgbd:=cam2/rgbd", "mask:=cam2/mask"]}
  - node: {name: background_subtractor3, executable: background_subtractor, remap: ["rgbd:=cam3/rgbd", "mask:=cam3/mask"]}
  - node: {name: temporal_depth_filter0, executable: temporal_depth_filter, remap: ["mask:=cam0/mask", "foreground:=cam0/fg"], timing_topic: timing/temporal_depth_filter0}
  - node: {name: temporal_depth_filter1, executable: temporal_depth_filter, remap: ["mask:=cam1/mask", "foreground:=cam1/fg"]}
  - node: {name: temporal_depth_filter2, executable: temporal_depth_filter, remap: ["mask:=cam2/mask", "foreground:=cam2/fg"]}
  - node: {name: temporal_depth_filter3, executable: temporal_depth_filter, remap: ["mask:=cam3/mask", "foreground:=cam3/fg"]}

  - node: {name: camera_driver0, executable: camera_driver, remap: ["rgbd:=cam0/rgbd"], timing_topic: timing/camera_driver0,
           params: {backend: bag, camera_index: 0, bag: {path: "$(var bag)", topic: cam0/rgbd, loop: true, realtime: true}}}
  - node: {name: camera_driver1, executable: camera_driver, remap: ["rgbd:=cam1/rgbd"],
           params: {backend: bag, camera_index: 1, bag: {path: "$(var bag)", topic: cam1/rgbd, loop: true, realtime: true}}}
  - node: {name: camera_driver2, executable: camera_driver, remap: ["rgbd:=cam2/rgbd"],
           params: {backend: bag, camera_index: 2, bag: {path: "$(var bag)", topic: cam2/rgbd, loop: true, realtime: true}}}
  - node: {name: camera_driver3, executable: camera_driver, remap: ["rgbd:=cam3/rgbd"],
           params: {backend: bag, camera_index: 3, bag: {path: "$(var bag)", topic: cam3/rgbd, loop: true, realtime: true}}}
