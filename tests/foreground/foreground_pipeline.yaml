# The foreground stage as processes: camera_driver (a synthetic exhibit's camera) ->
# background_subtractor -> temporal_depth_filter. Run by test_foreground_pipeline (which overrides
# `exhibit` with an absolute path and reads fg/mask and fg/foreground itself); by hand:
#   holo launch tests/foreground/foreground_pipeline.yaml --duration 20
# Every input is lockstep, so no frame is dropped and the run is deterministic.
launch:
  - arg: {name: exhibit, default: "configs/exhibits/gallery.yaml", description: "exhibit YAML"}
  - arg: {name: camera, default: "2", description: "camera index (gallery: the visitor passes camera 2)"}
  - arg: {name: start_frame, default: "40", description: "first exhibit frame after the background frames"}
  - arg: {name: frames, default: "80", description: "exhibit frames to play (then the camera ends)"}
  - arg: {name: rate_hz, default: "30", description: "camera rate"}
  - arg: {name: method, default: "pull_push", description: "temporal_depth_filter method"}

  - topic: {name: fg/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - topic: {name: fg/mask, type: holo/MaskFrame, slot_size: 2MiB}
  - topic: {name: fg/foreground, type: holo/ForegroundFrame, slot_size: 3MiB}

  - node:
      name: camera
      executable: camera_driver
      params:
        backend: synthetic
        camera_index: $(var camera)
        rate_hz: $(var rate_hz)
        synthetic:
          exhibit: $(var exhibit)
          mode: live
          threads: 1
          start_frame: $(var start_frame)
          frames: $(var frames)
          background_frames: 10
          loop: false
      remap: ["rgbd:=fg/rgbd"]

  - node:
      name: subtractor
      executable: background_subtractor
      lockstep: true
      remap: ["rgbd:=fg/rgbd", "mask:=fg/mask"]

  - node:
      name: filter
      executable: temporal_depth_filter
      lockstep: true
      params: {method: $(var method)}
      remap: ["mask:=fg/mask", "foreground:=fg/foreground"]
