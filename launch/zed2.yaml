# The exhibit on real hardware: four ZED2 / ZED2i cameras on the sides of the pyramid base (each
# chosen by its serial number), the same front end per camera as launch/synthetic.yaml (background
# subtractor, temporal depth filter, eye tracker; include/synthetic_camera.yaml, which holds nothing
# synthetic) and the same back end (merger, reflection tracer, compositor;
# include/reflection_back_end.yaml). `holo zed2 list` prints the serials of the cameras plugged in.
#   holo launch launch/zed2.yaml serial0:=28312345 serial1:=28312346 serial2:=28312347 serial3:=28312348
#   holo launch launch/zed2.yaml exhibit:=configs/exhibits/kitchen.yaml display:=fullscreen ...
# Camera poses: the exhibit's `calibration:` file (configs/calibration/<exhibit>.yaml); calibrate a
# camera while the graph runs with `holo calibrate --exhibit <name> --camera cam<k> ...`, which
# restarts camera_driver<k> and the merger (shared/calib/README.md). A camera without an entry
# there uses the exhibit's pose for its side.
# The rings of include/synthetic_camera.yaml hold 640x360 frames (2 MiB RgbdFrame slots): hd at
# depth_scale 0.5 (the default) or vga at 1.0; larger frames need larger slots there.
# Per-node parameters: nodes/<node>/README.md.
launch:
  - arg: {name: exhibit, default: "$(dirname)/../configs/exhibits/living_room.yaml", description: "virtual object, views, panorama; camera poses via its calibration: key"}
  - arg: {name: serial0, default: "", description: "serial of the ZED on side 0 ('' = the only camera present)"}
  - arg: {name: serial1, default: "", description: "serial of the ZED on side 1"}
  - arg: {name: serial2, default: "", description: "serial of the ZED on side 2"}
  - arg: {name: serial3, default: "", description: "serial of the ZED on side 3"}
  - arg: {name: resolution, default: "hd", description: "per-eye capture: 2k | fhd | hd | vga"}
  - arg: {name: fps, default: "30"}
  - arg: {name: depth_scale, default: "0.5", description: "output size / eye size (the rings fit 640x360)"}
  - arg: {name: matcher, default: "sgbm", description: "sgbm | bm"}
  - arg: {name: num_disparities, default: "0", description: "0 = derived from near_m"}
  - arg: {name: block_size, default: "5"}
  - arg: {name: near_m, default: "0.5", description: "closest depth the matcher searches (m)"}
  - arg: {name: method, default: "ours", description: "ours | ibl | ssrt | mcpt"}
  - arg: {name: view_size, default: "0", description: "square views of this size (0 = the exhibit's)"}
  - arg: {name: pyramid_layers, default: "6"}
  - arg: {name: point_budget, default: "80000"}
  - arg: {name: voxel_size_m, default: "0.01"}
  - arg: {name: merge_deadline_ms, default: "40", description: "live cameras: wait this long for the others"}
  - arg: {name: ssrt_steps, default: "64"}
  - arg: {name: spp, default: "4"}
  - arg: {name: threads, default: "2"}
  - arg: {name: layout, default: "cross", description: "cross | four_monitor"}
  - arg: {name: display, default: "window", description: "headless | window | fullscreen | per_monitor"}
  - arg: {name: output_dir, default: "", description: "compositor PNGs ('' = none)"}
  - arg: {name: eye_tracking, default: "true", description: "run the eye trackers and move the views to the tracked eyes"}
  - arg: {name: views_slot, default: "16MiB"}
  - arg: {name: display_slot, default: "12MiB"}

  # Back end first (the tracer prefilters theta before any camera streams), then the four front
  # ends (readers of cam<k>/rgbd), then the drivers, so every reader is attached at the first frame.
  - include: {file: include/reflection_back_end.yaml, args: {exhibit: "$(var exhibit)", method: "$(var method)", view_size: "$(var view_size)", pyramid_layers: "$(var pyramid_layers)", point_budget: "$(var point_budget)", voxel_size_m: "$(var voxel_size_m)", merge_deadline_ms: "$(var merge_deadline_ms)", merge_sync: "stamp", ssrt_steps: "$(var ssrt_steps)", spp: "$(var spp)", threads: "$(var threads)", layout: "$(var layout)", display: "$(var display)", output_dir: "$(var output_dir)", views_slot: "$(var views_slot)", display_slot: "$(var display_slot)", eye_tracking: "$(var eye_tracking)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "0", eye_tracking: "$(var eye_tracking)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "1", eye_tracking: "$(var eye_tracking)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "2", eye_tracking: "$(var eye_tracking)"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "3", eye_tracking: "$(var eye_tracking)"}}

  # The cameras. Each driver opens its ZED by serial, reconnects by serial after an unplug, and
  # takes its pose from the exhibit's calibration file when that has cam<k>.
  - node:
      name: camera_driver0
      executable: camera_driver
      params:
        backend: zed2
        camera_index: 0
        zed2: {serial: "$(var serial0)", resolution: $(var resolution), fps: $(var fps), depth_scale: $(var depth_scale), matcher: $(var matcher), num_disparities: $(var num_disparities), block_size: $(var block_size), near_m: $(var near_m), exhibit: "$(var exhibit)"}
      remap: ["rgbd:=cam0/rgbd"]
      timing_topic: timing/camera_driver0
      respawn: true
      watchdog_s: 10
  - node:
      name: camera_driver1
      executable: camera_driver
      params:
        backend: zed2
        camera_index: 1
        zed2: {serial: "$(var serial1)", resolution: $(var resolution), fps: $(var fps), depth_scale: $(var depth_scale), matcher: $(var matcher), num_disparities: $(var num_disparities), block_size: $(var block_size), near_m: $(var near_m), exhibit: "$(var exhibit)"}
      remap: ["rgbd:=cam1/rgbd"]
      timing_topic: timing/camera_driver1
      respawn: true
      watchdog_s: 10
  - node:
      name: camera_driver2
      executable: camera_driver
      params:
        backend: zed2
        camera_index: 2
        zed2: {serial: "$(var serial2)", resolution: $(var resolution), fps: $(var fps), depth_scale: $(var depth_scale), matcher: $(var matcher), num_disparities: $(var num_disparities), block_size: $(var block_size), near_m: $(var near_m), exhibit: "$(var exhibit)"}
      remap: ["rgbd:=cam2/rgbd"]
      timing_topic: timing/camera_driver2
      respawn: true
      watchdog_s: 10
  - node:
      name: camera_driver3
      executable: camera_driver
      params:
        backend: zed2
        camera_index: 3
        zed2: {serial: "$(var serial3)", resolution: $(var resolution), fps: $(var fps), depth_scale: $(var depth_scale), matcher: $(var matcher), num_disparities: $(var num_disparities), block_size: $(var block_size), near_m: $(var near_m), exhibit: "$(var exhibit)"}
      remap: ["rgbd:=cam3/rgbd"]
      timing_topic: timing/camera_driver3
      respawn: true
      watchdog_s: 10
