# Conditions (docs/launch_format.md#conditions): `if:` / `unless:` on node, topic and include
# entries, with the values substituted first, and a topic whose writer is conditional.
launch:
  - arg: {name: relay, default: "false"}
  - arg: {name: extra, default: "0"}
  - arg: {name: tracker, default: "true"}

  - topic: {name: t/pattern, type: holo/Blob, slot_size: 64KiB}
  - topic: {name: t/relayed, type: holo/Blob, slot_size: 64KiB, if: $(var relay)}
  - node: {name: publisher, executable: demo_publisher, remap: ["out:=t/pattern"]}
  - node: {name: relay, executable: demo_relay, remap: ["in:=t/pattern", "out:=t/relayed"], if: $(var relay)}
  # Twins: the subscriber reads the relay's topic when there is a relay, else the pattern.
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/relayed"], if: $(var relay)}
  - node: {name: subscriber, executable: demo_subscriber, remap: ["in:=t/pattern"], unless: "$(var relay)"}
  # A disabled include is not read: its file need not exist.
  - include: {file: no_such_file.yaml, if: $(var extra)}
  - include: {file: good_included.yaml, args: {topic: t/extra}, if: "$(var extra)"}
  # Read whether or not anything writes it (the tracer's eye/<k> with eye tracking off).
  - topic: {name: t/eye, type: holo/Blob, slot_size: 64KiB, expect_writer: $(var tracker)}
  - node: {name: tracker, executable: demo_publisher, remap: ["out:=t/eye"], if: $(var tracker)}
  - node: {name: eye_reader, executable: demo_subscriber, remap: ["in:=t/eye"]}
