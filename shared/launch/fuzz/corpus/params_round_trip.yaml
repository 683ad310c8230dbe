launch:
  - node: {name: n, executable: demo_publisher, params: {a: "\u0000x\ty", b: [1, {c: ~}], d: "", e: {f: {g: "q\"\\"}}}}
