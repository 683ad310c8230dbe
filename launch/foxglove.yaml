# A live synthetic exhibit watched in Foxglove: launch/synthetic.yaml (four camera drivers, their
# foreground chains, the merger, the reflection tracer and the compositor) plus foxglove_bridge, a
# Foxglove WebSocket server. In Foxglove: Open connection -> Foxglove WebSocket -> ws://127.0.0.1:8765;
# Image panels on /tracer/views/view0_rgb8 .. view3_rgb8 (the four views), /compositor/display/image,
# /cam<k>/fg/color, depth and mask; a 3D panel on /merger/cloud/points; a Plot panel on
# /timing/<node>.total_ms. Loopback only by default; a technician's laptop on the exhibit's
# network: foxglove_host:=0.0.0.0 (nodes/foxglove_bridge/README.md).
#   holo launch launch/foxglove.yaml
#   holo launch launch/foxglove.yaml foxglove_port:=9000 exhibit:=configs/exhibits/living_room.yaml
# Format: docs/launch_format.md.
launch:
  - arg: {name: exhibit, default: "$(dirname)/../configs/exhibits/living_room.yaml", description: "exhibit YAML"}
  - arg: {name: loop, default: "true", description: "replay the exhibit's timeline forever"}
  - arg: {name: camera_mode, default: "cache", description: "synthetic driver: cache (render once) or live"}
  - arg: {name: rate_hz, default: "30"}
  - arg: {name: pace_topic, default: "tracer/views", description: "camera drivers hold a frame while 2 ahead of this topic (a small machine)"}
  - arg: {name: foxglove_host, default: "127.0.0.1", description: "address the WebSocket server listens on"}
  - arg: {name: foxglove_port, default: "8765", description: "its TCP port (Foxglove's default)"}
  - arg: {name: preview_exposure, default: "1", description: "radiance scale of the views' rgb8 previews"}

  - include: {file: synthetic.yaml, args: {exhibit: "$(var exhibit)", loop: "$(var loop)", camera_mode: "$(var camera_mode)", rate_hz: "$(var rate_hz)", pace_topic: "$(var pace_topic)"}}
  - node:
      name: foxglove_bridge
      executable: foxglove_bridge
      params:
        host: "$(var foxglove_host)"
        port: $(var foxglove_port)
        preview_exposure: $(var preview_exposure)
        topics: [tracer/views, compositor/display, merger/cloud,
                 cam0/fg, cam1/fg, cam2/fg, cam3/fg,
                 timing/camera_driver0, timing/background_subtractor0, timing/temporal_depth_filter0,
                 timing/point_cloud_merger, timing/reflection_tracer, timing/compositor]
      reads: {tracer/views: holo/HdrViews, compositor/display: holo/DisplayFrame, merger/cloud: holo/PointCloud,
              cam0/fg: holo/ForegroundFrame, cam1/fg: holo/ForegroundFrame, cam2/fg: holo/ForegroundFrame,
              cam3/fg: holo/ForegroundFrame,
              timing/camera_driver0: holo/NodeTiming, timing/background_subtractor0: holo/NodeTiming,
              timing/temporal_depth_filter0: holo/NodeTiming, timing/point_cloud_merger: holo/NodeTiming,
              timing/reflection_tracer: holo/NodeTiming, timing/compositor: holo/NodeTiming}
      respawn: true
