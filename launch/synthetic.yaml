# The whole pipeline on a synthetic exhibit: four camera drivers playing the exhibit, four
# background subtractors, four temporal depth filters, the merger, the reflection tracer and the
# compositor. `holo eval` drives this file (configs/scenarios/eval.yaml); by hand:
#   holo launch launch/synthetic.yaml --duration 20
#   holo launch launch/synthetic.yaml method:=ibl display:=window
#   holo launch launch/synthetic.yaml exhibit:=configs/exhibits/living_room.yaml output_dir:=out/views
# Format: docs/launch_format.md. Per-node parameters: nodes/<node>/README.md.
launch:
  - arg: {name: exhibit, default: "$(dirname)/../configs/exhibits/living_room.yaml", description: "exhibit YAML"}
  - arg: {name: start_frame, default: "0"}
  - arg: {name: frames, default: "0", description: "frames to play (0 = the exhibit's timeline)"}
  - arg: {name: background_frames, default: "0", description: "gamma_s frames each driver publishes first (seq offset)"}
  - arg: {name: loop, default: "false"}
  - arg: {name: camera_mode, default: "cache", description: "synthetic driver: cache (render once) or live"}
  - arg: {name: rate_hz, default: "30"}
  - arg: {name: pace_topic, default: "", description: "camera drivers hold a frame while pace_lead ahead of this topic (live runs on a small machine: tracer/views; lockstep and eval runs: off)"}
  - arg: {name: pace_lead, default: "2", description: "with pace_topic: frames a driver may lead it by (1: no capture waits for the back end, fewer view sets per second)"}
  - arg: {name: lockstep, default: "false", description: "every node reads every frame (offline runs)"}
  - arg: {name: method, default: "ours", description: "ours | ibl | ssrt | mcpt"}
  - arg: {name: view_size, default: "0", description: "square views of this size (0 = the exhibit's)"}
  - arg: {name: pyramid_layers, default: "6", description: "layers of rho_gamma / rho_g (merger and tracer)"}
  - arg: {name: point_budget, default: "80000"}
  - arg: {name: voxel_size_m, default: "0.01"}
  - arg: {name: merge_deadline_ms, default: "5000", description: "wait for late cameras (drivers start staggered); live exhibits use ~25-40"}
  - arg: {name: merge_sync, default: "seq", description: "seq: same capture seq (lockstep runs); stamp: live cameras started at different times"}
  - arg: {name: ssrt_steps, default: "64"}
  - arg: {name: spp, default: "4", description: "ssrt / mcpt samples per pixel"}
  - arg: {name: threads, default: "2"}
  - arg: {name: layout, default: "cross", description: "cross | four_monitor"}
  - arg: {name: display, default: "headless", description: "headless | window | fullscreen | per_monitor"}
  - arg: {name: output_dir, default: "", description: "compositor PNGs ('' = none)"}
  - arg: {name: write_every, default: "1", description: "a PNG every N-th fresh frame (encoding one is most of the compositor's CPU: docs/perf/graph.md)"}
  - arg: {name: eye_tracking, default: "false", description: "run the four eye trackers and move the views to the tracked eyes (ground-truth runs keep the exhibit's eyes)"}
  - arg: {name: supersample, default: "1", description: "reflection_tracer: N x N samples per view pixel, box-filtered (holo eval and the reflection graph test use 2: the ground truth integrates each pixel)"}
  - arg: {name: truth, default: "", description: "holo eval's error budget: stages swapped for ground truth (mask, depth, cloud, radiance, static, psi_r; '' = none)"}
  - arg: {name: truth_spp, default: "64", description: "with truth: ground-truth paths per view pixel"}
  - arg: {name: truth_frames, default: "", description: "with truth: exhibit frames that get it, 'a,b' ('' = every frame)"}
  - arg: {name: render_scale, default: "1", description: "reflection_tracer: views rendered at this fraction of their size, resampled to it (holo eval's governor_front sweep)"}
  - arg: {name: frame_budget_ms, default: "0", description: "reflection_tracer: > 0 turns on the quality governor, which holds the tracer's frame time to this (docs/perf/governor.md)"}
  - arg: {name: governor_front, default: "", description: "with frame_budget_ms: the governor's speed-accuracy front (configs/exhibits/fronts/<exhibit>_<method>.yaml)"}
  - arg: {name: views_slot, default: "16MiB", description: "tracer/views slot: 4 x view^2 x 13 bytes + 1 KiB"}
  - arg: {name: display_slot, default: "12MiB", description: "compositor/display slot: canvas^2 x 4 bytes"}

  # The back end starts first: the tracer prefilters theta before any camera streams.
  - include: {file: include/reflection_back_end.yaml, args: {exhibit: "$(var exhibit)", lockstep: "$(var lockstep)", method: "$(var method)", view_size: "$(var view_size)", pyramid_layers: "$(var pyramid_layers)", point_budget: "$(var point_budget)", voxel_size_m: "$(var voxel_size_m)", merge_deadline_ms: "$(var merge_deadline_ms)", merge_sync: "$(var merge_sync)", ssrt_steps: "$(var ssrt_steps)", spp: "$(var spp)", threads: "$(var threads)", layout: "$(var layout)", display: "$(var display)", output_dir: "$(var output_dir)", write_every: "$(var write_every)", views_slot: "$(var views_slot)", display_slot: "$(var display_slot)", eye_tracking: "$(var eye_tracking)", supersample: "$(var supersample)", render_scale: "$(var render_scale)", frame_budget_ms: "$(var frame_budget_ms)", governor_front: "$(var governor_front)", truth: "$(var truth)", truth_spp: "$(var truth_spp)", truth_frames: "$(var truth_frames)", start_frame: "$(var start_frame)", background_frames: "$(var background_frames)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "0", lockstep: "$(var lockstep)", eye_tracking: "$(var eye_tracking)", truth: "$(var truth)", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", background_frames: "$(var background_frames)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "1", lockstep: "$(var lockstep)", eye_tracking: "$(var eye_tracking)", truth: "$(var truth)", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", background_frames: "$(var background_frames)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "2", lockstep: "$(var lockstep)", eye_tracking: "$(var eye_tracking)", truth: "$(var truth)", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", background_frames: "$(var background_frames)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "3", lockstep: "$(var lockstep)", eye_tracking: "$(var eye_tracking)", truth: "$(var truth)", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", background_frames: "$(var background_frames)"}}
  # Drivers last: every reader is attached when the first frame is published.
  - include: {file: include/synthetic_driver.yaml, args: {index: "0", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)", pace_topic: "$(var pace_topic)", pace_lead: "$(var pace_lead)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "1", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)", pace_topic: "$(var pace_topic)", pace_lead: "$(var pace_lead)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "2", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)", pace_topic: "$(var pace_topic)", pace_lead: "$(var pace_lead)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "3", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)", pace_topic: "$(var pace_topic)", pace_lead: "$(var pace_lead)"}}
