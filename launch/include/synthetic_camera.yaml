# One side of the front end: a synthetic camera driver, its background subtractor and its temporal
# depth filter (camera `index`), writing cam<index>/rgbd, cam<index>/mask and cam<index>/fg, and the
# eye tracker of that side (the visitor's eye for view <index>, on eye/<index>).
launch:
  - arg: {name: index}
  - arg: {name: exhibit}
  - arg: {name: start_frame, default: "0"}
  - arg: {name: frames, default: "0"}
  - arg: {name: background_frames, default: "0"}
  - arg: {name: loop, default: "false"}
  - arg: {name: mode, default: "cache"}
  - arg: {name: rate_hz, default: "30"}
  - arg: {name: lockstep, default: "false"}

  - topic: {name: cam$(var index)/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - topic: {name: cam$(var index)/mask, type: holo/MaskFrame, slot_size: 3MiB}
  - topic: {name: cam$(var index)/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: timing/camera_driver$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/background_subtractor$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/temporal_depth_filter$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: eye/$(var index), type: holo/EyePosition, slot_size: 4KiB}

  - node:
      name: camera_driver$(var index)
      executable: camera_driver
      params:
        backend: synthetic
        camera_index: $(var index)
        rate_hz: $(var rate_hz)
        synthetic: {exhibit: "$(var exhibit)", mode: $(var mode), start_frame: $(var start_frame), frames: $(var frames), background_frames: $(var background_frames), loop: $(var loop)}
      remap: ["rgbd:=cam$(var index)/rgbd"]
      timing_topic: timing/camera_driver$(var index)
      ready_timeout_s: 600
  - node:
      name: background_subtractor$(var index)
      executable: background_subtractor
      remap: ["rgbd:=cam$(var index)/rgbd", "mask:=cam$(var index)/mask"]
      lockstep: $(var lockstep)
      timing_topic: timing/background_subtractor$(var index)
  - node:
      name: temporal_depth_filter$(var index)
      executable: temporal_depth_filter
      remap: ["mask:=cam$(var index)/mask", "foreground:=cam$(var index)/fg"]
      lockstep: $(var lockstep)
      timing_topic: timing/temporal_depth_filter$(var index)
  - node:
      name: eye_tracker$(var index)
      executable: eye_tracker
      params: {view_index: $(var index)}
      remap: ["rgbd:=cam$(var index)/rgbd", "eye:=eye/$(var index)"]
