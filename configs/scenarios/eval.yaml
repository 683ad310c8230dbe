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
    - "supersample:=2"                # every method: 2 x 2 psi_r samples per pixel, box-filtered (the
                                      # ground truth integrates its pixels; docs/perf/reflection.md 4.2)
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
    # The quality governor's knobs (profile governor_front); a template may set several arguments.
    render_scale: "render_scale:={value}"
    render_scale_ss1: "render_scale:={value} supersample:=1"
    supersample: "supersample:={value}"
  # Table 3: which node steps make each paper step ("node" or "node:step", '*' at the end of a
  # name matches any suffix, e.g. camera_driver* for the four drivers; their times are summed
  # per frame, over parallel cameras too: the paper's steps ran one after the other on one GPU).
  cpu_groups:   # Table 3 from CPU time: ring topics whose writer processes form each group
    cameras: [cam0/rgbd, cam1/rgbd, cam2/rgbd, cam3/rgbd]        # the four camera drivers (step 1)
    subtractors: [cam0/mask, cam1/mask, cam2/mask, cam3/mask]    # background_subtractor x 4 (step 2)
    depth_filters: [cam0/fg, cam1/fg, cam2/fg, cam3/fg]          # temporal_depth_filter x 4 (step 2)
    merger: ["merger/cloud"]          # point_cloud_merger (step 2)
    tracer: ["tracer/views"]          # reflection_tracer (steps 3-5)
    compositor: ["compositor/display"]
  table3:
    # The tracer's `publish` step is left out: in lockstep it includes waiting for the readers to
    # release a slot (back-pressure), not work. pyramid_input/pyramids/grid are the foreground
    # lookups' set-up (the paper's step 3; for ibl they feed the environment map, step 4).
    ours:
      step1: ["camera_driver*"]
      step2: ["background_subtractor*", "temporal_depth_filter*", "point_cloud_merger*"]
      step3: ["reflection_tracer:trace_hit_points", "reflection_tracer:pyramid_input", "reflection_tracer:pyramids",
              "reflection_tracer:grid", "reflection_tracer:trace_fg"]
      step4: ["reflection_tracer:static_ibl"]
      step5: ["reflection_tracer:composite"]
    ibl:
      step1: ["camera_driver*"]
      step2: ["background_subtractor*", "temporal_depth_filter*", "point_cloud_merger*"]
      step4: ["reflection_tracer:trace_hit_points", "reflection_tracer:pyramid_input", "reflection_tracer:pyramids",
              "reflection_tracer:grid", "reflection_tracer:env_map", "reflection_tracer:ibl_all"]

profiles:
  quick:                  # CI (CTest eval_quick): one exhibit, few frames, low-spp ground truth
    exhibits: [living_room]
    objects: [vase]
    methods: [ours, ibl]
    start_frame: 64       # as tests/reflection/reflection_graph_test.cpp: frames 64..75 through
    frames: 12            # the graph after the gamma_s frames, frame 75 scored (t = 2.5 s: the
    eval_frames: [75]     # book 0.6 m in front of side 0, the ball 0.6 m in front of side 1)
    view_size: 96
    gt_spp: 64
    mcpt_spp: [1, 4, 16]
    sweeps: {}
    require: {ours_over_ibl_max: 1.0}   # ours must keep its lead over IBL (issue 6)
    stability: [exposure_jump]          # must hold (configs/scenarios/stability.yaml)
  governor_front:         # the reflection_tracer governor's front: holo eval --profile governor_front, then
                          # holo eval --export-front (configs/exhibits/fronts/, docs/perf/governor.md)
    exhibits: [living_room]
    objects: [vase]
    methods: [ours]
    start_frame: 56       # frames 56..75: the tracer's CPU ms per frame over 17 of them
    frames: 20
    eval_frames: [69, 72, 75]  # scored (pooled); frame 75 as quick (the book and the ball in front of sides 0, 1)
    view_size: 256        # nearer the exhibit's 512 than the tables' 96: the knobs' cost ratios grow with it
    gt_spp: 256
    sweeps:               # from the base (render_scale 1, supersample 2 as every run): one knob at a time
      ours:
        render_scale_ss1: [0.5, 0.625, 0.75, 0.875]
        supersample: [1, 3]
        render_scale: [0.75]
  budget_check:           # CTest eval_budget_check: the error budget is complete (shared/eval/budget.hpp)
    exhibits: [living_room]
    objects: [vase]
    methods: [ours]
    start_frame: 72       # the quick profile's scored frame 75 (book and ball in front of sides 0, 1)
    frames: 4
    eval_frames: [75]
    view_size: 64
    gt_spp: 32
    budget:
      stages: [radiance, static, psi_r]  # the tracer's stages; with all three ours is the ground truth's estimator
      steps: all          # only the run with every stage swapped
      spp_factor: 4       # its paths per pixel and the floor's: 4 x gt_spp
      floor_max: 1.25     # must land within 1.25 x the noise floor (expected ratio 1: same estimator, other seed)
  budget:                 # docs/results/budget.md: the error budget of every exhibit x object (about 9 min per
                          # case on the loaded 2-core machine: 12 truth runs, each playing up to its frame)
    exhibits: [living_room, kitchen, gallery]
    objects: [vase, kettle, tripod]
    methods: [ours]
    start_frame: 60       # as the full profile
    frames: 16
    eval_frames: [70, 75]
    view_size: 96
    gt_spp: 256
    budget:
      stages: [mask, depth, cloud, radiance, static, psi_r]
      spp_factor: 4
      floor_max: 1.25
  full:                   # the documented results (docs/results/); sized for about 30-40 min on
                          # the 2-core machine shared with other sessions (docs/results/README.md)
    exhibits: [living_room, kitchen, gallery]
    objects: [vase, kettle, tripod]
    methods: [ours, ibl, ssrt]  # Table 1 on every exhibit x object; mcpt as a sweep (below)
    start_frame: 60       # frames 60..75 through the graph after the gamma_s frames
    frames: 16
    eval_frames: [70, 75] # scored (pooled): the actors hold their objects 0.55-0.65 m from the axis
    view_size: 96
    gt_spp: 256
    mcpt_spp: [1, 4, 16, 64]
    sweep_exhibits: [living_room]
    sweep_every_exhibit: [mcpt]   # the MCPT comparison needs its curve on every exhibit
    ideal_sensor_methods: [ours, ibl]  # + every exhibit (first object) with the sensor model off
    sweeps:               # on the first object (the speed-accuracy chart, step-time charts)
      ours:
        view_size: [48, 128, 192]
        layers: [3]
        voxel_m: [0.005, 0.02, 0.04]
        points: [2000, 6000]
      ssrt:
        ssrt_steps: [16, 128]
      mcpt:
        spp: [1, 4, 16, 64]
    stability: [all]
