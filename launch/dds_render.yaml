# Render side of an exhibit split over two machines: dds_bridge receives cam<k>/fg from the
# capture side (launch/dds_capture.yaml) over DDS and writes them into this machine's rings, where
# the back end reads them as it would from local foreground chains: point_cloud_merger ->
# reflection_tracer -> compositor. Only the bridged topics cross; everything else stays on rings.
# The default Cyclone configuration binds to the loopback interface (both sides on one machine);
# across two PCs use configs/dds/network.xml, which takes the interface and the capture PC from
# HOLO_DDS_INTERFACE and HOLO_DDS_PEER (nodes/dds_bridge/README.md).
#   holo launch launch/dds_render.yaml --prefix ren
# Format: docs/launch_format.md. The bridge's parameters: nodes/dds_bridge/README.md.
launch:
  - arg: {name: exhibit, default: "$(dirname)/../configs/exhibits/living_room.yaml", description: "exhibit YAML (the tracer's scene)"}
  - arg: {name: lockstep, default: "false", description: "every node and the bridge take every frame (reliable DDS QoS); offline runs and tests"}
  - arg: {name: method, default: "ours", description: "ours | ibl | ssrt | mcpt"}
  - arg: {name: view_size, default: "0", description: "square views of this size (0 = the exhibit's)"}
  - arg: {name: pyramid_layers, default: "6"}
  - arg: {name: point_budget, default: "80000"}
  - arg: {name: voxel_size_m, default: "0.01"}
  - arg: {name: merge_deadline_ms, default: "5000", description: "wait for late cameras"}
  - arg: {name: merge_sync, default: "seq", description: "seq: same capture seq; stamp: live cameras"}
  - arg: {name: ssrt_steps, default: "64"}
  - arg: {name: spp, default: "4"}
  - arg: {name: threads, default: "2"}
  - arg: {name: layout, default: "cross"}
  - arg: {name: display, default: "headless"}
  - arg: {name: output_dir, default: ""}
  - arg: {name: write_every, default: "1"}
  - arg: {name: supersample, default: "1"}
  - arg: {name: views_slot, default: "16MiB"}
  - arg: {name: display_slot, default: "12MiB"}
  - arg: {name: dds_config, default: "$(dirname)/../configs/dds/loopback.xml", description: "Cyclone DDS XML: loopback only by default; two PCs: configs/dds/network.xml (nodes/dds_bridge/README.md)"}
  - arg: {name: domain_id, default: "0", description: "DDS domain (ROS_DOMAIN_ID)"}
  - arg: {name: qos, default: "lockstep", description: "DDS QoS, the same on both sides: lockstep (reliable, credit flow control: a live sender skips ring frames instead of DDS losing them; docs/perf/dds.md) | sensor (ROS 2's best effort) | auto"}
  - arg: {name: lockstep_timeout_s, default: "10", description: "lockstep: how long the bridge waits for a slow reader before it drops a frame"}

  - topic: {name: cam0/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: cam1/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: cam2/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  - topic: {name: cam3/fg, type: holo/ForegroundFrame, slot_size: 3MiB}
  # The tracer opens its eye ports and the compositor its timing overlay inputs whether or not
  # anything writes them; the eye trackers and the front end's timings stay on the capture side.
  - topic: {name: eye/0, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/1, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/2, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: eye/3, type: holo/EyePosition, slot_size: 4KiB, expect_writer: false}
  - topic: {name: timing/temporal_depth_filter0, type: holo/NodeTiming, slot_size: 4KiB, expect_writer: false}
  - topic: {name: timing/camera_driver0, type: holo/NodeTiming, slot_size: 4KiB, expect_writer: false}

  # The back end first (the tracer prefilters theta), the bridge last: in a lockstep run every
  # reader of cam<k>/fg is attached before the first frame is written.
  - include: {file: include/reflection_back_end.yaml, args: {exhibit: "$(var exhibit)", lockstep: "$(var lockstep)", method: "$(var method)", view_size: "$(var view_size)", pyramid_layers: "$(var pyramid_layers)", point_budget: "$(var point_budget)", voxel_size_m: "$(var voxel_size_m)", merge_deadline_ms: "$(var merge_deadline_ms)", merge_sync: "$(var merge_sync)", ssrt_steps: "$(var ssrt_steps)", spp: "$(var spp)", threads: "$(var threads)", layout: "$(var layout)", display: "$(var display)", output_dir: "$(var output_dir)", write_every: "$(var write_every)", views_slot: "$(var views_slot)", display_slot: "$(var display_slot)", eye_tracking: "false", supersample: "$(var supersample)"}}
  - node:
      name: dds_bridge
      executable: dds_bridge
      params:
        domain_id: $(var domain_id)
        config: "$(var dds_config)"
        lockstep_timeout_s: $(var lockstep_timeout_s)
        qos: $(var qos)
        receive: [cam0/fg, cam1/fg, cam2/fg, cam3/fg]
      writes: {cam0/fg: holo/ForegroundFrame, cam1/fg: holo/ForegroundFrame, cam2/fg: holo/ForegroundFrame, cam3/fg: holo/ForegroundFrame}
      lockstep: $(var lockstep)
      respawn: true
