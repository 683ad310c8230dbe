# The paper's "Kettle": the Utah teapot (configs/meshes/teapot.obj: z up, centred, 32 x 15.75 units)
# scaled to 29 cm spout to handle and 14 cm tall, lifted to stand on the base; polished silver
# (F0 of silver), nearly a mirror.
virtual_object:
  name: kettle
  pose: {position: [0, 0, 0.0709], rpy_deg: [0, 0, 30], scale: 0.009}
  parts:
    - name: body
      mesh: {type: file, path: ../../meshes/teapot.obj}
      material: {f0: [0.97, 0.96, 0.91], roughness: 0.05}
