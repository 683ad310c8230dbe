# The demo graph: a test-pattern publisher -> a relay -> a subscriber that prints rates.
# Runs without any hardware; the README's main job until the pipeline exists:
#   holo launch launch/demo.yaml --duration 10
#   holo launch launch/demo.yaml rate_hz:=120 payload:=1MiB
# Format: docs/launch_format.md.
launch:
  - arg: {name: rate_hz, default: "30", description: "frames per second of the publisher"}
  - arg: {name: payload, default: "256KiB", description: "payload bytes per frame"}
  - arg: {name: slot_size, default: "2MiB", description: "ring slot size (payload + header)"}

  - topic: {name: demo/pattern, type: holo/Blob, slot_size: $(var slot_size)}
  - topic: {name: demo/relayed, type: holo/Blob, slot_size: $(var slot_size)}

  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: $(var rate_hz), payload_bytes: $(var payload), frame_id: pattern}
      remap: ["out:=demo/pattern"]
      respawn: true

  - node:
      name: relay
      executable: demo_relay
      remap: ["in:=demo/pattern", "out:=demo/relayed"]
      respawn: true

  - node:
      name: subscriber
      executable: demo_subscriber
      params: {report_period_s: 1.0}
      remap: ["in:=demo/relayed"]
      respawn: true
