# The back end of every exhibit: point_cloud_merger -> reflection_tracer -> compositor, reading
# cam<k>/fg (k = 0..3) and writing merger/cloud, tracer/views and compositor/display. The including
# file declares cam<k>/fg, eye/<k> and the timing topics of camera 0 the compositor's overlay shows.
launch:
  - arg: {name: exhibit}
  - arg: {name: lockstep, default: "false"}
  - arg: {name: method, default: "ours"}
  - arg: {name: view_size, default: "0"}
  - arg: {name: pyramid_layers, default: "6"}
  - arg: {name: point_budget, default: "80000"}
  - arg: {name: voxel_size_m, default: "0.01"}
  - arg: {name: merge_deadline_ms, default: "25"}
  - arg: {name: merge_sync, default: "seq", description: "seq (lockstep, bags) | stamp (live cameras)"}
  - arg: {name: ssrt_steps, default: "64"}
  - arg: {name: spp, default: "4"}
  - arg: {name: render_scale, default: "1", description: "reflection_tracer: views rendered at this fraction of their size and resampled (0.05..1)"}
  - arg: {name: frame_budget_ms, default: "0", description: "reflection_tracer: > 0 turns on the quality governor, which holds this frame time (0 = off)"}
  - arg: {name: governor_front, default: "", description: "reflection_tracer: the governor's speed-accuracy front (configs/exhibits/fronts/)"}
  - arg: {name: threads, default: "2"}
  - arg: {name: layout, default: "cross"}
  - arg: {name: display, default: "headless"}
  - arg: {name: output_dir, default: ""}
  - arg: {name: write_every, default: "1", description: "with output_dir: a PNG every N-th fresh frame (encoding one is most of the compositor's CPU: docs/perf/graph.md)"}
  - arg: {name: views_slot, default: "16MiB"}
  - arg: {name: display_slot, default: "12MiB"}
  - arg: {name: eye_tracking, default: "false", description: "move the views to the tracked eyes"}
  - arg: {name: truth, default: "", description: "reflection_tracer: stages swapped for ground truth (holo eval --budget; '' = none)"}
  - arg: {name: truth_spp, default: "64"}
  - arg: {name: truth_frames, default: ""}
  - arg: {name: start_frame, default: "0", description: "with truth: the exhibit frame of the first non-background seq"}
  - arg: {name: background_frames, default: "0"}
  - arg: {name: supersample, default: "1", description: "reflection_tracer: N x N samples per view pixel, box-filtered (anti-aliasing; N^2 the tracer's per-pixel work)"}

  - topic: {name: merger/cloud, type: holo/PointCloud, slot_size: 4MiB}
  - topic: {name: tracer/views, type: holo/HdrViews, slot_size: $(var views_slot)}
  - topic: {name: compositor/display, type: holo/DisplayFrame, slot_size: $(var display_slot)}
  - topic: {name: timing/point_cloud_merger, type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/reflection_tracer, type: holo/NodeTiming, slot_size: 4KiB}
  - topic: {name: timing/compositor, type: holo/NodeTiming, slot_size: 4KiB}

  - node:
      name: point_cloud_merger
      executable: point_cloud_merger
      params:
        deadline_ms: $(var merge_deadline_ms)
        sync: $(var merge_sync)
        voxel_leaf_m: $(var voxel_size_m)
        max_points: $(var point_budget)
        levels: $(var pyramid_layers)
        truth: "$(var truth)"
      remap: ["fg0:=cam0/fg", "fg1:=cam1/fg", "fg2:=cam2/fg", "fg3:=cam3/fg", "cloud:=merger/cloud"]
      lockstep: $(var lockstep)
      timing_topic: timing/point_cloud_merger
      respawn: true
      watchdog_s: 10
  - node:
      name: reflection_tracer
      executable: reflection_tracer
      params:
        exhibit: "$(var exhibit)"
        method: $(var method)
        view_size: $(var view_size)
        levels: $(var pyramid_layers)
        ssrt_steps: $(var ssrt_steps)
        spp: $(var spp)
        render_scale: $(var render_scale)
        frame_budget_ms: $(var frame_budget_ms)
        governor_front: "$(var governor_front)"
        threads: $(var threads)
        eye_tracking: $(var eye_tracking)
        supersample: $(var supersample)
        truth: "$(var truth)"
        truth_spp: $(var truth_spp)
        truth_frames: "$(var truth_frames)"
        truth_start_frame: $(var start_frame)
        truth_background_frames: $(var background_frames)
      remap: ["cloud:=merger/cloud", "fg0:=cam0/fg", "fg1:=cam1/fg", "fg2:=cam2/fg", "fg3:=cam3/fg",
              "views:=tracer/views", "eye0:=eye/0", "eye1:=eye/1", "eye2:=eye/2", "eye3:=eye/3"]
      lockstep: $(var lockstep)
      timing_topic: timing/reflection_tracer
      respawn: true
      watchdog_s: 10
      ready_timeout_s: 300
  - node:
      name: compositor
      executable: compositor
      params:
        layout: $(var layout)
        display: $(var display)
        output_dir: "$(var output_dir)"
        write_every: $(var write_every)
      # Never lockstep: the display must not hold the pipeline back (it shows the last good view).
      remap: ["views:=tracer/views", "display:=compositor/display", "timing0:=timing/point_cloud_merger",
              "timing1:=timing/reflection_tracer", "timing2:=timing/temporal_depth_filter0",
              "timing3:=timing/camera_driver0"]
      timing_topic: timing/compositor
      respawn: true
      watchdog_s: 10
