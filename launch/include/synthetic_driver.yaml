# The synthetic camera driver of side `index`: plays the exhibit's RGBD frames on cam<index>/rgbd
# (declared by include/synthetic_camera.yaml).
launch:
  - arg: {name: index}
  - arg: {name: exhibit}
  - arg: {name: start_frame, default: "0"}
  - arg: {name: frames, default: "0"}
  - arg: {name: background_frames, default: "0"}
  - arg: {name: loop, default: "false"}
  - arg: {name: mode, default: "cache"}
  - arg: {name: rate_hz, default: "30"}
  - arg: {name: pace_topic, default: "", description: "demand pacing: hold the next frame while pace_lead ahead of this topic ('' = off)"}
  - arg: {name: pace_lead, default: "2", description: "with pace_topic: frames the driver may lead it by"}

  - node:
      name: camera_driver$(var index)
      executable: camera_driver
      params:
        backend: synthetic
        camera_index: $(var index)
        rate_hz: $(var rate_hz)
        pace_topic: "$(var pace_topic)"
        pace_lead: $(var pace_lead)
        synthetic: {exhibit: "$(var exhibit)", mode: $(var mode), start_frame: $(var start_frame), frames: $(var frames), background_frames: $(var background_frames), loop: $(var loop)}
      remap: ["rgbd:=cam$(var index)/rgbd"]
      timing_topic: timing/camera_driver$(var index)
      respawn: true
      watchdog_s: 10
      ready_timeout_s: 600
