# The paper's "Tripod": a brass bowl on three splayed legs, several parts and two materials
# (polished bowl, brushed legs), about 24 cm tall.
virtual_object:
  name: tripod
  pose: {position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1.0}
  parts:
    - name: bowl
      mesh:
        type: revolution
        segments: 72
        profile: [[0.0, 0.16], [0.03, 0.162], [0.07, 0.18], [0.095, 0.21], [0.1, 0.235],
                  [0.092, 0.24], [0.0, 0.2]]
      material: {f0: [0.91, 0.78, 0.42], roughness: 0.08}
    - name: leg0
      mesh: {type: cylinder, radius: 0.009, height: 0.175, segments: 16}
      pose: {position: [0.07, 0.0, 0.0], rpy_deg: [0, -14, 0]}
      material: {f0: [0.91, 0.78, 0.42], roughness: 0.3}
    - name: leg1
      mesh: {type: cylinder, radius: 0.009, height: 0.175, segments: 16}
      pose: {position: [-0.035, 0.0606, 0.0], rpy_deg: [12.1, 7, 0]}
      material: {f0: [0.91, 0.78, 0.42], roughness: 0.3}
    - name: leg2
      mesh: {type: cylinder, radius: 0.009, height: 0.175, segments: 16}
      pose: {position: [-0.035, -0.0606, 0.0], rpy_deg: [-12.1, 7, 0]}
      material: {f0: [0.91, 0.78, 0.42], roughness: 0.3}
