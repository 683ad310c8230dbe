# publisher -> relay -> subscriber, every node respawned after a short fixed delay and, with
# watchdog_s > 0, watched for a silent heartbeat (tests/reliability/fault_test.cpp).
launch:
  - arg: {name: watchdog_s, default: "0"}
  - arg: {name: respawn, default: "true"}
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}
  - topic: {name: t/relayed, type: holo/Blob, slot_size: 16KiB}
  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: 100, payload_bytes: 4KiB}
      remap: ["out:=t/pattern"]
      respawn: $(var respawn)
      respawn_delay_s: 0.2
      respawn_max_delay_s: 0.2
      respawn_max: 1000
      watchdog_s: $(var watchdog_s)
  - node:
      name: relay
      executable: demo_relay
      remap: ["in:=t/pattern", "out:=t/relayed"]
      respawn: $(var respawn)
      respawn_delay_s: 0.2
      respawn_max_delay_s: 0.2
      respawn_max: 1000
      watchdog_s: $(var watchdog_s)
  - node:
      name: subscriber
      executable: demo_subscriber
      remap: ["in:=t/relayed"]
      respawn: $(var respawn)
      respawn_delay_s: 0.2
      respawn_max_delay_s: 0.2
      respawn_max: 1000
      watchdog_s: $(var watchdog_s)
