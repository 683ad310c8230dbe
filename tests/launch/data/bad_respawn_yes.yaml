# YAML 1.1's yes/on are not booleans here: respawn, wait_ready and lockstep take true/false/1/0.
launch:
  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"], respawn: yes}
  - node: {name: listener, executable: demo_subscriber, remap: ["in:=t/pattern"], wait_ready: on, lockstep: 1}
