# publisher -> relay -> subscriber, plus a monitor reading the publisher directly.
launch:
  - arg: {name: rate_hz, default: "100"}
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}
  - topic: {name: t/relayed, type: holo/Blob, slot_size: 16KiB}
  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: $(var rate_hz), payload_bytes: 4KiB}
      remap: ["out:=t/pattern"]
  - node: {name: relay, executable: demo_relay, remap: ["in:=t/pattern", "out:=t/relayed"]}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/relayed"]}
  - node: {name: monitor, executable: demo_subscriber, remap: ["in:=t/pattern"]}
