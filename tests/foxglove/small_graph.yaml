# tests/foxglove: the rings of a small exhibit graph's outputs (the test process writes them) and
# foxglove_bridge on a free loopback port (port 0: the bridge logs the one it got).
launch:
  - topic: {name: tracer/views, type: holo/HdrViews, slot_size: 1MiB, expect_writer: false}
  - topic: {name: merger/cloud, type: holo/PointCloud, slot_size: 256KiB, expect_writer: false}
  - topic: {name: timing/reflection_tracer, type: holo/NodeTiming, slot_size: 4KiB, expect_writer: false}
  - node:
      name: foxglove_bridge
      executable: foxglove_bridge
      params:
        port: 0
        topics: [tracer/views, merger/cloud, timing/reflection_tracer]
      reads: {tracer/views: holo/HdrViews, merger/cloud: holo/PointCloud, timing/reflection_tracer: holo/NodeTiming}
