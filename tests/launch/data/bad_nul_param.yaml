# A parameter name with a NUL byte (YAML escape \u0000): refused, since argv cannot carry it.
launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 16KiB}
  - node: {name: publisher, executable: demo_publisher, params: {"ab\u0000cd": 1}, remap: ["out:=t/pattern"]}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/pattern"]}
