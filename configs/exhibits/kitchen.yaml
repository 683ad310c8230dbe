# Kitchen: a chrome kettle (the Utah teapot) on the pyramid; a visitor in a green apron stands
# just behind view 3's eye and holds a yellow bag out towards side 3, 0.6 m from the axis; a red
# apple is held up in front of side 0, 0.55-0.65 m from the axis. Everything that moves stays low
# and close, so it is reflected with real parallax and the facing camera sees it (> 0.25 m deep).
# Schema and conventions: docs/exhibits.md.
name: kitchen
calibration: ../calibration/kitchen.yaml   # camera poses from `holo calibrate`; no file = the poses below
timeline: {duration_s: 8.0, frame_rate_hz: 30}

pyramid:
  base_size_m: 0.6
  base_height_m: 0.9
  glass_height_m: 0.45
  base_texture: {type: noise, color_a: [0.06, 0.05, 0.05], color_b: [0.18, 0.16, 0.15], scale_m: 0.04}

virtual_object:
  name: kettle
  # The teapot is 15.75 units tall and centred on its origin (configs/meshes/README.md).
  pose: {position: [0, 0, 0.0827], rpy_deg: [0, 0, 30], scale: 0.0105}
  parts:
    - name: body
      mesh: {type: file, path: ../meshes/teapot.obj}
      material: {f0: [0.91, 0.92, 0.92], roughness: 0.08}

cameras:
  width: 640
  height: 360
  hfov_deg: 110
  vfov_deg: 70
  min_depth_m: 0.2
  max_depth_m: 20.0
  rate_hz: 30
  mount_distance_m: 0.31
  mount_height_m: -0.06
  pitch_deg: 12

panorama: {position: [0, 0, 0.3], width: 1024, height: 512}

views:
  width: 512
  height: 512
  fov_deg: 28
  target: [0, 0, 0.085]
  distance_m: 0.85
  height_m: 0.3

sensor:
  enabled: true
  seed: 23

background:
  - name: floor
    mesh: {type: plane, size: [5.0, 4.6]}
    pose: {position: [0.3, 0.0, -0.9]}
    texture: {type: checker, color_a: [0.75, 0.74, 0.7], color_b: [0.2, 0.2, 0.22], scale_m: 0.3}
  - name: ceiling
    mesh: {type: plane, size: [5.0, 4.6]}
    pose: {position: [0.3, 0.0, 1.7], rpy_deg: [180, 0, 0]}
    texture: {type: noise, color_a: [0.8, 0.8, 0.78], color_b: [0.88, 0.88, 0.86], scale_m: 0.3}
  - name: wall_east
    mesh: {type: plane, size: [2.6, 4.6]}
    pose: {position: [2.8, 0, 0.4], rpy_deg: [0, -90, 0]}
    texture: {type: checker, color_a: [0.85, 0.85, 0.8], color_b: [0.7, 0.72, 0.75], scale_m: 0.1}
  - name: window
    mesh: {type: plane, size: [1.0, 1.8]}
    pose: {position: [2.78, -0.8, 0.7], rpy_deg: [0, -90, 0]}
    texture: {type: gradient, color_a: [1.6, 1.9, 2.6], color_b: [2.6, 2.6, 2.4], scale_m: 0.5}
  - name: wall_west
    mesh: {type: plane, size: [2.6, 4.6]}
    pose: {position: [-2.2, 0, 0.4], rpy_deg: [0, 90, 0]}
    texture: {type: stripes, color_a: [0.85, 0.7, 0.45], color_b: [0.75, 0.6, 0.38], scale_m: 0.3, axis: 1}
  - name: wall_north
    mesh: {type: plane, size: [5.0, 2.6]}
    pose: {position: [0.3, 2.3, 0.4], rpy_deg: [90, 0, 0]}
    texture: {type: noise, color_a: [0.6, 0.75, 0.8], color_b: [0.5, 0.65, 0.72], scale_m: 0.25}
  - name: wall_south
    mesh: {type: plane, size: [5.0, 2.6]}
    pose: {position: [0.3, -2.3, 0.4], rpy_deg: [-90, 0, 0]}
    texture: {type: noise, color_a: [0.75, 0.72, 0.62], color_b: [0.65, 0.62, 0.52], scale_m: 0.25}
  - name: counter
    mesh: {type: box, size: [0.65, 3.2, 0.9]}
    pose: {position: [-1.85, 0.2, -0.45]}
    texture: {type: stripes, color_a: [0.55, 0.35, 0.2], color_b: [0.4, 0.25, 0.14], scale_m: 0.4, axis: 1}
  - name: counter_top
    mesh: {type: box, size: [0.7, 3.25, 0.05]}
    pose: {position: [-1.85, 0.2, 0.025]}
    texture: {type: noise, color_a: [0.2, 0.2, 0.22], color_b: [0.45, 0.45, 0.48], scale_m: 0.03}
  - name: upper_cabinets
    mesh: {type: box, size: [0.4, 3.2, 0.7]}
    pose: {position: [-2.0, 0.2, 1.0]}
    texture: {type: stripes, color_a: [0.9, 0.9, 0.88], color_b: [0.7, 0.7, 0.68], scale_m: 0.5, axis: 1}
  - name: fridge
    mesh: {type: box, size: [0.7, 0.7, 1.9]}
    pose: {position: [1.2, 1.9, 0.05]}
    texture: {type: constant, color_a: [0.85, 0.86, 0.88]}
  - name: fruit_bowl
    mesh: {type: sphere, radius: 0.16, segments: 24}
    pose: {position: [-1.8, -0.6, 0.12]}
    texture: {type: checker, color_a: [0.95, 0.55, 0.05], color_b: [0.3, 0.7, 0.1], scale_m: 0.06}
  - name: blue_books
    mesh: {type: box, size: [0.25, 0.5, 0.3]}
    pose: {position: [-1.9, 1.0, 0.2]}
    texture: {type: stripes, color_a: [0.05, 0.15, 0.85], color_b: [0.1, 0.3, 0.95], scale_m: 0.05, axis: 1}
  - name: lamp
    mesh: {type: box, size: [1.2, 0.25, 0.06]}
    pose: {position: [0.0, 0.0, 1.65]}
    texture: {type: constant, color_a: [3.2, 3.0, 2.7]}
  - name: table
    mesh: {type: box, size: [1.0, 0.8, 0.05]}
    pose: {position: [1.4, -1.4, -0.15]}
    texture: {type: stripes, color_a: [0.6, 0.4, 0.22], color_b: [0.5, 0.32, 0.18], scale_m: 0.07, axis: 0}
  - name: table_leg
    mesh: {type: cylinder, radius: 0.06, height: 0.72}
    pose: {position: [1.4, -1.4, -0.9]}
    texture: {type: constant, color_a: [0.15, 0.15, 0.15]}

actors:
  - name: visitor
    loop: true
    path:   # facing +y, towards side 3 of the pyramid
      - {t_s: 0.0, position: [0.4, -1.12, -0.9], yaw_deg: 98}
      - {t_s: 2.5, position: [0.05, -1.1, -0.9], yaw_deg: 90}
      - {t_s: 4.5, position: [-0.4, -1.14, -0.9], yaw_deg: 80}
      - {t_s: 6.5, position: [0.1, -1.1, -0.9], yaw_deg: 92}
      - {t_s: 8.0, position: [0.4, -1.12, -0.9], yaw_deg: 98}
    parts:
      - name: legs
        mesh: {type: cylinder, radius: 0.13, height: 0.8}
        texture: {type: noise, color_a: [0.2, 0.18, 0.16], color_b: [0.3, 0.27, 0.24], scale_m: 0.05}
      - name: torso
        mesh: {type: cylinder, radius: 0.17, height: 0.62}
        pose: {position: [0, 0, 0.8]}
        texture: {type: noise, color_a: [0.1, 0.6, 0.15], color_b: [0.05, 0.45, 0.1], scale_m: 0.05}
      - name: head
        mesh: {type: sphere, radius: 0.11, segments: 20}
        pose: {position: [0, 0, 1.55]}
        texture: {type: noise, color_a: [0.6, 0.42, 0.3], color_b: [0.5, 0.34, 0.24], scale_m: 0.03}
      - name: arm
        mesh: {type: box, size: [0.4, 0.08, 0.08]}
        pose: {position: [0.3, 0.1, 1.04], rpy_deg: [0, 8, 0]}
        texture: {type: noise, color_a: [0.1, 0.6, 0.15], color_b: [0.05, 0.45, 0.1], scale_m: 0.05}
      - name: yellow_bag   # 0.52 m in front of the visitor: ~0.6 m from the axis, z -0.07..0.21
        mesh: {type: box, size: [0.08, 0.3, 0.28]}
        pose: {position: [0.52, 0.1, 0.97]}
        texture: {type: noise, color_a: [0.95, 0.8, 0.05], color_b: [0.85, 0.45, 0.02], scale_m: 0.04}
  - name: apple
    loop: true
    path:   # held up and moved about in front of side 0
      - {t_s: 0.0, position: [0.6, 0.25, 0.1]}
      - {t_s: 2.0, position: [0.56, 0.05, 0.16]}
      - {t_s: 4.0, position: [0.62, -0.2, 0.08]}
      - {t_s: 6.0, position: [0.58, 0.05, 0.14]}
      - {t_s: 8.0, position: [0.6, 0.25, 0.1]}
    parts:
      - name: apple
        mesh: {type: sphere, radius: 0.065, segments: 24}
        texture: {type: noise, color_a: [0.9, 0.05, 0.03], color_b: [0.6, 0.02, 0.02], scale_m: 0.02}
