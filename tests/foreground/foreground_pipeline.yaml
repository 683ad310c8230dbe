# The foreground stage as processes: camera_driver (synthetic exhibit, camera 0) ->
# background_subtractor -> temporal_depth_filter. Run by test_foreground_pipeline (which overrides
# `exhibit` with an absolute path and reads cam0/mask and cam0/foreground itself); by hand:
#   holo launch tests/foreground/foreground_pipeline.yaml --duration 20
# Every input is lockstep, so no frame is dropped and the run is deterministic.
launch:
  - arg: {name: exhibit, default: "configs/exhibits/living_room.yaml", description: "exhibit YAML"}
  - arg: {name: start_frame, default: "0", description: "first exhibit frame after the background frames"}
  - arg: {name: frames, default: "90", description: "exhibit frames to play (then the camera ends)"}
  - arg: {name: rate_hz, default: "30", description: "camera rate"}
  - arg: {name: method, default: "pull_push", description: "temporal_depth_filter method"}

  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - topic: {name: cam0/mask, type: holo/MaskFrame, slot_size: 2MiB}
  - topic: {name: cam0/foreground, type: holo/ForegroundFrame, slot_size: 3MiB}

  - node:
      name: cam0
      executable: camera_driver
      params:
        backend: synthetic
        camera_index: 0
        rate_hz: $(var rate_hz)
        synthetic:
          exhibit: $(var exhibit)
          mode: live
          threads: 1
          start_frame: $(var start_frame)
          frames: $(var frames)
          background_frames: 10
          loop: false
      remap: ["rgbd:=cam0/rgbd"]

  - node:
      name: bgs0
      executable: background_subtractor
      lockstep: true
      remap: ["rgbd:=cam0/rgbd", "mask:=cam0/mask"]

  - node:
      name: tdf0
      executable: temporal_depth_filter
      lockstep: true
      params: {method: $(var method)}
      remap: ["mask:=cam0/mask", "foreground:=cam0/foreground"]
