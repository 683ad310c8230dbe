launch:
  - include: {file: a.yaml}
  - node: {name: relay, executable: demo_relay, remap: ["in:=x/in", "out:=x/out"], writes: {x/out: holo/Blob}}
  - topic: {name: x/in, type: holo/Blob, slot_size: 1KiB}
  - topic: {name: x/out, type: holo/MaskFrame, slot_size: 1KiB}
#@file a.yaml
launch:
  - include: {file: ../holo-launch-fuzz/b.yaml}
#@file b.yaml
launch:
  - include: {file: a.yaml}
  - include: {file: /etc/passwd}
  - include: {file: ../../../../etc/hostname}
