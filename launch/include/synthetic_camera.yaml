# One side of the front end (camera `index`): its topics, background subtractor, temporal depth
# filter and eye tracker (the visitor's eye for view <index>, on eye/<index>). The camera driver that
# writes cam<index>/rgbd is started separately (include/synthetic_driver.yaml) after every reader,
# so a lockstep run loses no frame to a reader that has not attached yet.
launch:
  - arg: {name: index}
  - arg: {name: lockstep, default: "false"}

  - topic: {name: cam$(var index)/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - topic: {name: cam$(var index)/mask, type: holo/MaskFrame, slot_size: 3MiB}
  - topic: {name: cam$(var index)/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: timing/camera_driver$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/background_subtractor$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/temporal_depth_filter$(var index), type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: eye/$(var index), type: holo/EyePosition, slot_size: 4KiB}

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
