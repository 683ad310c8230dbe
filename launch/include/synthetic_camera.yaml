# One side of the front end (camera `index`): its topics, background subtractor, temporal depth
# filter and, with eye_tracking true, eye tracker (the visitor's eye for view <index>, on
# eye/<index>). The camera driver that writes cam<index>/rgbd is started separately
# (include/synthetic_driver.yaml) after every reader, so a lockstep run loses no frame to a reader
# that has not attached yet.
# eye/<index> is declared either way: the reflection tracer opens its eye ports at start-up even
# when it does not read them (eye_tracking false), so only the tracker itself is conditional; the
# four trackers cost more CPU per frame than any other stage (docs/perf/graph.md).
launch:
  - arg: {name: index}
  - arg: {name: lockstep, default: "false"}
  - arg: {name: eye_tracking, default: "true", description: "run the eye tracker of this side (true | false)"}
  - arg: {name: truth, default: "", description: "holo eval's error budget: stages swapped for ground truth (the subtractor acts on mask, the depth filter on depth; '' = none)"}
  - arg: {name: exhibit, default: "", description: "with truth: the exhibit the driver plays"}
  - arg: {name: start_frame, default: "0", description: "with truth: the driver's start_frame"}
  - arg: {name: background_frames, default: "0", description: "with truth: the driver's background_frames"}

  - topic: {name: cam$(var index)/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - topic: {name: cam$(var index)/mask, type: holo/MaskFrame, slot_size: 3MiB}
  - topic: {name: cam$(var index)/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: timing/camera_driver$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/background_subtractor$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/temporal_depth_filter$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: eye/$(var index), type: holo/EyePosition, slot_size: 4KiB, expect_writer: $(var eye_tracking)}
  - topic: {name: timing/eye_tracker$(var index), type: holo/NodeTiming, slot_size: 4KiB, if: $(var eye_tracking)}

  - node:
      name: background_subtractor$(var index)
      executable: background_subtractor
      params: {truth: "$(var truth)", truth_exhibit: "$(var exhibit)", truth_start_frame: $(var start_frame), truth_background_frames: $(var background_frames)}
      remap: ["rgbd:=cam$(var index)/rgbd", "mask:=cam$(var index)/mask"]
      lockstep: $(var lockstep)
      timing_topic: timing/background_subtractor$(var index)
      respawn: true
      watchdog_s: 10
  - node:
      name: temporal_depth_filter$(var index)
      executable: temporal_depth_filter
      params: {truth: "$(var truth)", truth_exhibit: "$(var exhibit)", truth_start_frame: $(var start_frame), truth_background_frames: $(var background_frames)}
      remap: ["mask:=cam$(var index)/mask", "foreground:=cam$(var index)/fg"]
      lockstep: $(var lockstep)
      timing_topic: timing/temporal_depth_filter$(var index)
      respawn: true
      watchdog_s: 10
  - node:
      name: eye_tracker$(var index)
      if: $(var eye_tracking)
      executable: eye_tracker
      params: {view_index: $(var index)}
      remap: ["rgbd:=cam$(var index)/rgbd", "eye:=eye/$(var index)"]
      timing_topic: timing/eye_tracker$(var index)
      respawn: true
      watchdog_s: 10
