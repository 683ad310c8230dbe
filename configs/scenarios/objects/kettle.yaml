# The paper's "Kettle": the Utah teapot (configs/meshes/teapot.obj, original units, z up) scaled to
# about 19 cm across, polished silver (F0 of silver), nearly a mirror.
virtual_object:
  name: kettle
  pose: {position: [0, 0, 0], rpy_deg: [0, 0, 30], scale: 0.03}
  parts:
    - name: body
      mesh: {type: file, path: ../../meshes/teapot.obj}
      material: {f0: [0.97, 0.96, 0.91], roughness: 0.05}
