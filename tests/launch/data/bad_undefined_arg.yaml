launch:
  - arg: {name: rate, default: "30"}
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node:
      name: publisher
      executable: demo_publisher
      params: {rate_hz: $(var rat)}
      remap: ["out:=t/pattern"]
