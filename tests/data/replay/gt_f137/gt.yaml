exhibit: replay_living_room
content_hash: d7bb42f90e26d7a5
frame: 137
time_s: 4.566666666666666
spp: 256
bounces: 5
seed: 1
width: 64
height: 64
region_threshold: 0.2
views:
  - {view: 0, rays: 844770, seconds: 0.54, rays_per_s: 1558802, covered_px: 808, region_px: 79}
  - {view: 1, rays: 831196, seconds: 0.51, rays_per_s: 1629968, covered_px: 808, region_px: 61}
  - {view: 2, rays: 833232, seconds: 0.51, rays_per_s: 1626330, covered_px: 808, region_px: 44}
  - {view: 3, rays: 1026356, seconds: 0.53, rays_per_s: 1938839, covered_px: 808, region_px: 72}
