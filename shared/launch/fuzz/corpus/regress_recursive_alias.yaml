launch:
  - arg: &a {name: a, default: "x"}
  - arg: {name: b, default: "$(var a)$(var a)"}
  - arg: {name: c, default: "$(var b)$(var b)"}
  - node: &n {name: n2, executable: camera_driver, params: {p: &l [1, 2, 3], q: [*l, *n]}, remap: ["rgbd:=cam/rgbd"]}
  - topic: {name: cam/rgbd, type: holo/RgbdFrame, slot_size: 16}
  - node: {name: n2, executable: unknown_thing, reads: [cam/rgbd: holo/NoSuchType], args: ["$(var c)"]}
