# A parameter name with a NUL byte (a fuzzer find): the launcher refuses it; argv cannot carry a NUL.
launch:
  - node: {name: n, executable: demo_publisher, params: {&a= "\u0000x\ty", b: [1, {c: ~}], d: "", e: {f: {g: "q\"\\"}}}}
