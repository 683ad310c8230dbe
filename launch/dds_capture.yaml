# Capture side of an exhibit split over two machines: the four synthetic camera drivers and their
# foreground chains (background subtractor, temporal depth filter), with dds_bridge sending
# cam<k>/fg over DDS in ROS 2's conventions (rt/cam<k>/fg/color, .../depth, .../mask,
# .../confidence, .../camera_info, .../holo_meta). launch/dds_render.yaml is the other side.
# The default Cyclone configuration binds to the loopback interface (both sides on one machine);
# across two PCs use configs/dds/network.xml, which takes the interface and the render PC from
# HOLO_DDS_INTERFACE and HOLO_DDS_PEER (nodes/dds_bridge/README.md).
#   holo launch launch/dds_capture.yaml --prefix cap     # and on the render side:
#   holo launch launch/dds_render.yaml --prefix ren
# Format: docs/launch_format.md. The bridge's parameters: nodes/dds_bridge/README.md.
launch:
  - arg: {name: exhibit, default: "$(dirname)/../configs/exhibits/living_room.yaml", description: "exhibit YAML"}
  - arg: {name: start_frame, default: "0"}
  - arg: {name: frames, default: "0", description: "frames to play (0 = the exhibit's timeline)"}
  - arg: {name: background_frames, default: "0", description: "gamma_s frames each driver publishes first"}
  - arg: {name: loop, default: "false"}
  - arg: {name: camera_mode, default: "cache", description: "synthetic driver: cache (render once) or live"}
  - arg: {name: rate_hz, default: "30"}
  - arg: {name: lockstep, default: "false", description: "every node and the bridge take every frame (reliable DDS QoS); offline runs and tests"}
  - arg: {name: dds_config, default: "$(dirname)/../configs/dds/loopback.xml", description: "Cyclone DDS XML: loopback only by default; two PCs: configs/dds/network.xml (nodes/dds_bridge/README.md)"}
  - arg: {name: domain_id, default: "0", description: "DDS domain (ROS_DOMAIN_ID)"}
  - arg: {name: qos, default: "lockstep", description: "DDS QoS, the same on both sides: lockstep (reliable, credit flow control: a live sender skips ring frames instead of DDS losing them; docs/perf/dds.md) | sensor (ROS 2's best effort) | auto"}
  - arg: {name: lockstep_timeout_s, default: "10", description: "lockstep: how long the bridge waits for a slow reader before it drops a frame"}
  - arg: {name: wait_for_readers, default: "0", description: "hold the first frame of each topic until this many DDS readers matched (lockstep runs: 1)"}
  - arg: {name: match_timeout_s, default: "10", description: "then send anyway (a warning)"}

  - include: {file: include/synthetic_camera.yaml, args: {index: "0", lockstep: "$(var lockstep)", eye_tracking: "false"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "1", lockstep: "$(var lockstep)", eye_tracking: "false"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "2", lockstep: "$(var lockstep)", eye_tracking: "false"}}
  - include: {file: include/synthetic_camera.yaml, args: {index: "3", lockstep: "$(var lockstep)", eye_tracking: "false"}}
  # Before the drivers: in a lockstep run the bridge is attached when the first frame is published.
  - node:
      name: dds_bridge
      executable: dds_bridge
      params:
        domain_id: $(var domain_id)
        config: "$(var dds_config)"
        lockstep_timeout_s: $(var lockstep_timeout_s)
        qos: $(var qos)
        send: [cam0/fg, cam1/fg, cam2/fg, cam3/fg]
        wait_for_readers: $(var wait_for_readers)
        match_timeout_s: $(var match_timeout_s)
      reads: {cam0/fg: holo/ForegroundFrame, cam1/fg: holo/ForegroundFrame, cam2/fg: holo/ForegroundFrame, cam3/fg: holo/ForegroundFrame}
      lockstep: $(var lockstep)
      respawn: true
  - include: {file: include/synthetic_driver.yaml, args: {index: "0", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "1", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "2", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)"}}
  - include: {file: include/synthetic_driver.yaml, args: {index: "3", exhibit: "$(var exhibit)", start_frame: "$(var start_frame)", frames: "$(var frames)", background_frames: "$(var background_frames)", loop: "$(var loop)", mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)"}}
