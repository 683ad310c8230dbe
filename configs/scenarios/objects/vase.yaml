# The paper's "Vase": a copper vase of revolution (the living_room exhibit's object), about 25 cm
# tall, standing on the pyramid base. `holo eval` swaps this block into an exhibit
# (shared/eval/variants.hpp); schema of virtual_object: docs/exhibits.md.
virtual_object:
  name: vase
  pose: {position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1.0}
  parts:
    - name: body
      mesh:
        type: revolution
        segments: 96
        profile: [[0.0, 0.0], [0.045, 0.0], [0.05, 0.008], [0.07, 0.045], [0.085, 0.09],
                  [0.08, 0.13], [0.055, 0.17], [0.036, 0.2], [0.038, 0.225], [0.05, 0.245],
                  [0.046, 0.25], [0.0, 0.242]]
      material: {f0: [0.95, 0.64, 0.54], roughness: 0.12}
