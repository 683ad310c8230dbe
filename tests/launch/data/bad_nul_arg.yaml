# A NUL byte cannot pass through a command line: an error, not an argument cut short.
launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"], args: ["ok", "rate_hz:=5\0; rm -rf"]}
