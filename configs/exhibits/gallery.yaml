# Gallery: a bronze tripod vessel (bowl + three legs, one material each) in a hall with sculptures;
# a visitor in blue stands just behind view 2's eye holding a green bag out towards side 2, 0.6 m
# from the axis, and an orange ball is bounced slowly in front of side 3, 0.55-0.65 m from the axis.
# Everything that moves stays low and close, so it is reflected with real parallax and the facing
# camera sees it (> 0.25 m deep, below the top edge of its view).
# Schema and conventions: docs/exhibits.md.
name: gallery
calibration: ../calibration/gallery.yaml   # camera poses from `holo calibrate`; no file = the poses below
timeline: {duration_s: 8.0, frame_rate_hz: 30}

pyramid:
  base_size_m: 0.6
  base_height_m: 0.9
  glass_height_m: 0.45
  base_texture: {type: noise, color_a: [0.12, 0.1, 0.08], color_b: [0.22, 0.19, 0.16], scale_m: 0.05}

virtual_object:
  name: tripod
  pose: {position: [0, 0, 0], rpy_deg: [0, 0, 0], scale: 1.0}
  parts:
    - name: bowl
      mesh:
        type: revolution
        segments: 96
        profile: [[0.0, 0.07], [0.04, 0.072], [0.07, 0.085], [0.088, 0.11], [0.095, 0.14],
                  [0.096, 0.16], [0.09, 0.166], [0.084, 0.16], [0.08, 0.135], [0.065, 0.11],
                  [0.035, 0.095], [0.0, 0.092]]
      material: {f0: [0.95, 0.7, 0.38], roughness: 0.18}
    - name: leg0
      mesh: {type: cylinder, radius: 0.008, height: 0.09, segments: 16}
      pose: {position: [0.075, 0, 0], rpy_deg: [0, -12, 0]}
      material: {f0: [0.7, 0.5, 0.3], roughness: 0.35}
    - name: leg1
      mesh: {type: cylinder, radius: 0.008, height: 0.09, segments: 16}
      pose: {position: [-0.0375, 0.065, 0], rpy_deg: [0, -12, 120]}
      material: {f0: [0.7, 0.5, 0.3], roughness: 0.35}
    - name: leg2
      mesh: {type: cylinder, radius: 0.008, height: 0.09, segments: 16}
      pose: {position: [-0.0375, -0.065, 0], rpy_deg: [0, -12, 240]}
      material: {f0: [0.7, 0.5, 0.3], roughness: 0.35}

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
  fov_deg: 22
  target: [0, 0, 0.09]
  distance_m: 0.85
  height_m: 0.35

sensor:
  enabled: true
  seed: 37

background:
  - name: floor
    mesh: {type: plane, size: [9.0, 9.0]}
    pose: {position: [0, 0, -0.9]}
    texture: {type: noise, color_a: [0.7, 0.68, 0.64], color_b: [0.45, 0.43, 0.4], scale_m: 0.35}
  - name: ceiling
    mesh: {type: plane, size: [9.0, 9.0]}
    pose: {position: [0, 0, 3.1], rpy_deg: [180, 0, 0]}
    texture: {type: checker, color_a: [0.5, 0.48, 0.45], color_b: [0.4, 0.38, 0.35], scale_m: 1.0}
  - name: skylight
    mesh: {type: plane, size: [2.5, 2.5]}
    pose: {position: [0, 0, 3.08], rpy_deg: [180, 0, 0]}
    texture: {type: constant, color_a: [3.0, 3.1, 3.3]}
  - name: wall_east
    mesh: {type: plane, size: [4.0, 9.0]}
    pose: {position: [4.5, 0, 1.1], rpy_deg: [0, -90, 0]}
    texture: {type: noise, color_a: [0.55, 0.15, 0.12], color_b: [0.45, 0.1, 0.08], scale_m: 0.3}
  - name: wall_west
    mesh: {type: plane, size: [4.0, 9.0]}
    pose: {position: [-4.5, 0, 1.1], rpy_deg: [0, 90, 0]}
    texture: {type: noise, color_a: [0.15, 0.2, 0.45], color_b: [0.1, 0.14, 0.35], scale_m: 0.3}
  - name: wall_north
    mesh: {type: plane, size: [9.0, 4.0]}
    pose: {position: [0, 4.5, 1.1], rpy_deg: [90, 0, 0]}
    texture: {type: stripes, color_a: [0.7, 0.65, 0.55], color_b: [0.6, 0.55, 0.45], scale_m: 0.6, axis: 0}
  - name: wall_south
    mesh: {type: plane, size: [9.0, 4.0]}
    pose: {position: [0, -4.5, 1.1], rpy_deg: [-90, 0, 0]}
    texture: {type: stripes, color_a: [0.7, 0.65, 0.55], color_b: [0.6, 0.55, 0.45], scale_m: 0.6, axis: 0}
  - name: green_sculpture_plinth
    mesh: {type: box, size: [0.5, 0.5, 1.0]}
    pose: {position: [1.8, 1.6, -0.4]}
    texture: {type: constant, color_a: [0.85, 0.85, 0.82]}
  - name: green_sculpture
    mesh: {type: sphere, radius: 0.3, segments: 32}
    pose: {position: [1.8, 1.6, 0.4]}
    texture: {type: noise, color_a: [0.1, 0.7, 0.2], color_b: [0.05, 0.4, 0.1], scale_m: 0.08}
  - name: orange_sculpture_plinth
    mesh: {type: box, size: [0.5, 0.5, 1.0]}
    pose: {position: [-1.6, -1.8, -0.4]}
    texture: {type: constant, color_a: [0.85, 0.85, 0.82]}
  - name: orange_sculpture
    mesh: {type: cylinder, radius: 0.18, height: 0.8, segments: 24}
    pose: {position: [-1.6, -1.8, 0.1]}
    texture: {type: stripes, color_a: [0.95, 0.45, 0.05], color_b: [0.8, 0.3, 0.03], scale_m: 0.1, axis: 2}
  - name: shield
    mesh: {type: cylinder, radius: 0.5, height: 0.04, segments: 48}
    pose: {position: [-4.45, 0.8, 1.0], rpy_deg: [0, 90, 0]}
    texture: {type: checker, color_a: [0.9, 0.75, 0.1], color_b: [0.75, 0.1, 0.05], scale_m: 0.15}
  - name: pillar_ne
    mesh: {type: cylinder, radius: 0.25, height: 4.0}
    pose: {position: [3.0, 3.0, -0.9]}
    texture: {type: noise, color_a: [0.8, 0.78, 0.72], color_b: [0.6, 0.58, 0.52], scale_m: 0.2}
  - name: pillar_sw
    mesh: {type: cylinder, radius: 0.25, height: 4.0}
    pose: {position: [-3.0, -3.0, -0.9]}
    texture: {type: noise, color_a: [0.8, 0.78, 0.72], color_b: [0.6, 0.58, 0.52], scale_m: 0.2}
  - name: bench
    mesh: {type: box, size: [1.6, 0.45, 0.45]}
    pose: {position: [0.2, 2.6, -0.675]}
    texture: {type: stripes, color_a: [0.35, 0.22, 0.12], color_b: [0.25, 0.15, 0.08], scale_m: 0.1, axis: 0}

actors:
  - name: visitor
    loop: true
    path:   # facing +x, towards side 2 of the pyramid
      - {t_s: 0.0, position: [-1.12, 0.4, -0.9], yaw_deg: -8}
      - {t_s: 2.5, position: [-1.1, 0.0, -0.9], yaw_deg: 0}
      - {t_s: 4.5, position: [-1.14, -0.4, -0.9], yaw_deg: 10}
      - {t_s: 6.5, position: [-1.1, 0.1, -0.9], yaw_deg: -2}
      - {t_s: 8.0, position: [-1.12, 0.4, -0.9], yaw_deg: -8}
    parts:
      - name: legs
        mesh: {type: cylinder, radius: 0.13, height: 0.8}
        texture: {type: noise, color_a: [0.1, 0.1, 0.12], color_b: [0.2, 0.2, 0.24], scale_m: 0.05}
      - name: coat
        mesh: {type: cylinder, radius: 0.18, height: 0.65}
        pose: {position: [0, 0, 0.78]}
        texture: {type: stripes, color_a: [0.1, 0.25, 0.7], color_b: [0.2, 0.4, 0.85], scale_m: 0.08, axis: 2}
      - name: head
        mesh: {type: sphere, radius: 0.11, segments: 20}
        pose: {position: [0, 0, 1.55]}
        texture: {type: noise, color_a: [0.85, 0.65, 0.5], color_b: [0.75, 0.55, 0.42], scale_m: 0.03}
      - name: arm
        mesh: {type: box, size: [0.4, 0.08, 0.08]}
        pose: {position: [0.3, -0.1, 1.04], rpy_deg: [0, 8, 0]}
        texture: {type: stripes, color_a: [0.1, 0.25, 0.7], color_b: [0.2, 0.4, 0.85], scale_m: 0.08, axis: 0}
      - name: green_bag   # 0.52 m in front of the visitor: ~0.6 m from the axis, z -0.055..0.195
        mesh: {type: box, size: [0.08, 0.3, 0.25]}
        pose: {position: [0.52, -0.1, 0.97]}
        texture: {type: noise, color_a: [0.1, 0.75, 0.2], color_b: [0.05, 0.55, 0.1], scale_m: 0.04}
  - name: orange_ball
    loop: true
    path:   # in front of side 3
      - {t_s: 0.0, position: [-0.25, -0.6, 0.07]}
      - {t_s: 2.0, position: [-0.05, -0.56, 0.17]}
      - {t_s: 4.0, position: [0.2, -0.62, 0.08]}
      - {t_s: 6.0, position: [0.0, -0.58, 0.16]}
      - {t_s: 8.0, position: [-0.25, -0.6, 0.07]}
    parts:
      - name: ball
        mesh: {type: sphere, radius: 0.07, segments: 24}
        texture: {type: checker, color_a: [1.0, 0.45, 0.0], color_b: [0.9, 0.25, 0.0], scale_m: 0.03}
