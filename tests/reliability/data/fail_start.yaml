# A node whose start-up fails (NodeContext::fail_start), respawned twice and then failed, beside
# a publisher that runs on (tests/reliability/fault_test.cpp).
launch:
  - arg: {name: on_exit, default: "ignore"}
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}
  - node:
      name: failer
      executable: reliability_fail_start
      params: {reason: "cannot start rendering: no such panorama"}
      respawn: true
      respawn_delay_s: 0.1
      respawn_max_delay_s: 0.1
      respawn_max: 2
      on_exit: $(var on_exit)
  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: 50, payload_bytes: 1KiB}
      remap: ["out:=t/pattern"]
