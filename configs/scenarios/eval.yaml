# What `holo eval` runs (shared/eval/README.md). Paths are relative to the repository root.
# `holo eval --quick` uses profiles.quick, `holo eval` profiles.full.

# How the real graph is driven: one `holo launch` per (exhibit variant, method, knob setting), all
# nodes in lockstep, the camera drivers playing the synthetic exhibit. The names on the right are
# the launch file's arguments (launch/<file>.yaml, owned by the pipeline).
graph:
  launch: launch/synthetic.yaml
  views_topic: tracer/views
  tracer_node: reflection_tracer      # its NodeTiming total is the "frame time" of a method
  cloud_topic: merger/cloud           # points per frame (step time vs foreground points)
  # The harness paces the four camera drivers in step (shared/eval/graph_runner.hpp, CameraGate):
  # camera frame N+1 is let through once every camera's foreground frame N is out, so the merger,
  # which keeps only the newest frame per camera, always sees the four frames of one capture.
  # Off since point_cloud_merger syncs by seq in lockstep itself (sync: seq); to turn it on:
  #   cameras: [cam0/rgbd, cam1/rgbd, cam2/rgbd, cam3/rgbd]
  #   after: [cam0/fg, cam1/fg, cam2/fg, cam3/fg]
  gate: {cameras: [], after: []}
  background_frames: 5                # gamma_s frames the drivers publish first (seq offset)
  args:                               # every run; {exhibit} {start} {frames} {size} {bg} substituted
    - "exhibit:={exhibit}"
    - "background_frames:={bg}"
    - "start_frame:={start}"
    - "frames:={frames}"
    - "view_size:={size}"
    - "lockstep:=true"
  method_args:                        # per method
    ours: ["method:=ours"]
    ibl: ["method:=ibl"]
    ssrt: ["method:=ssrt"]
    mcpt: ["method:=mcpt"]
  knob_args:                          # sweep knob -> launch argument ({value} substituted)
    view_size: "view_size:={value}"
    layers: "pyramid_layers:={value}"
    points: "point_budget:={value}"
    voxel_m: "voxel_size_m:={value}"
    ssrt_steps: "ssrt_steps:={value}"
    spp: "spp:={value}"
  # Table 3: which node steps make each paper step ("node" or "node:step", '*' at the end of a
  # name matches any suffix, e.g. camera_driver* for the four drivers; their times are summed
  # per frame, over parallel cameras too: the paper's steps ran one after the other on one GPU).
  table3:
    ours:
      step1: ["camera_driver*"]
      step2: ["background_subtractor*", "temporal_depth_filter*", "point_cloud_merger*"]
      step3: ["reflection_tracer:trace_hit_points", "reflection_tracer:pyramids", "reflection_tracer:grid",
              "reflection_tracer:trace_fg"]
      step4: ["reflection_tracer:static_ibl"]
      step5: ["reflection_tracer:composite"]
    ibl:
      step1: ["camera_driver*"]
      step2: ["background_subtractor*", "temporal_depth_filter*", "point_cloud_merger*"]
      step4: ["reflection_tracer:trace_hit_points", "reflection_tracer:env_map", "reflection_tracer:ibl_all"]

profiles:
  quick:                  # CI: one exhibit, small views, few frames, low-spp ground truth
    exhibits: [living_room]
    objects: [vase]
    methods: [ours, ibl]
    start_frame: 124      # the ball passes the vase at frame 135 (t = 4.5 s)
    frames: 12            # played through the graph: 124..135
    eval_frames: [135]    # exhibit frames scored against ground truth
    view_size: 48
    gt_spp: 64
    mcpt_spp: [1, 4, 16]
    sweeps: {}
  full:                   # the documented results (docs/results/); about 40 min on 2 shared cores
    exhibits: [living_room, kitchen, gallery]
    objects: [vase, kettle, tripod]
    methods: [ours, ibl, ssrt]  # Table 1 on every exhibit x object; mcpt only in the sweep
    start_frame: 112      # the actors come closest to the object around frames 120-139
    frames: 28            # 112..139
    eval_frames: [125, 139]
    view_size: 96
    camera_size: [320, 180]   # the 2-core machine cannot run 4 x 640x360 chains at a useful rate
    gt_spp: 256
    mcpt_spp: [1, 2, 4, 8, 16, 32, 64]
    sweep_exhibits: [living_room]
    sweeps:               # on the first object of sweep_exhibits (the speed-accuracy chart)
      ours:
        view_size: [64, 160]
        layers: [3]
        points: [20000]
      ssrt:
        ssrt_steps: [16]
      mcpt:
        spp: [1, 4, 16]
  session:                # what the 2026-12-12 session could afford (docs/results/README.md): the
                          # full profile with the vase only and a smaller sweep
    exhibits: [living_room, kitchen, gallery]
    objects: [vase]
    methods: [ours, ibl, ssrt]
    start_frame: 112
    frames: 28
    eval_frames: [125, 139]
    view_size: 96
    camera_size: [320, 180]
    gt_spp: 256
    mcpt_spp: [1, 2, 4, 8, 16, 32, 64]
    sweep_exhibits: [living_room]
    sweeps:
      ours:
        view_size: [64, 160]
      mcpt:
        spp: [1, 4, 16]
