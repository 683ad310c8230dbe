# A publisher that aborts after a few frames, respawned with backoff until the cap; a subscriber
# on another topic that must keep running throughout.
launch:
  - topic: {name: t/crashy, type: holo/Blob, slot_size: 64KiB}
  - topic: {name: t/steady, type: holo/Blob, slot_size: 64KiB}
  - node:
      name: crashy
      executable: demo_publisher
      params: {rate_hz: 50, payload_bytes: 1KiB, crash_after_frames: 3}
      remap: ["out:=t/crashy"]
      respawn: true
      respawn_delay_s: 0.1
      respawn_max_delay_s: 5
      respawn_max: 2
      respawn_window_s: 60
  - node:
      name: steady
      executable: demo_publisher
      params: {rate_hz: 50, payload_bytes: 1KiB}
      remap: ["out:=t/steady"]
  - node: {name: listener, executable: demo_subscriber, remap: ["in:=t/steady"]}
