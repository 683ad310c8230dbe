# The launch ends when `crashy` fails for good (no respawn): holo launch exits 1.
launch:
  - topic: {name: t/crashy, type: holo/Blob, slot_size: 16KiB}
  - node:
      name: crashy
      executable: demo_publisher
      params: {rate_hz: 50, payload_bytes: 1KiB, crash_after_frames: 25}
      remap: ["out:=t/crashy"]
      on_exit: shutdown
  - node: {name: listener, executable: demo_subscriber, remap: ["in:=t/crashy"]}
