exhibit: replay_living_room
content_hash: d7bb42f90e26d7a5
frame: 128
time_s: 4.266666666666667
spp: 256
bounces: 5
seed: 1
width: 64
height: 64
region_threshold: 0.2
views:
  - {view: 0, rays: 844770, seconds: 0.55, rays_per_s: 1536338, covered_px: 808, region_px: 81}
  - {view: 1, rays: 831368, seconds: 0.70, rays_per_s: 1186371, covered_px: 808, region_px: 59}
  - {view: 2, rays: 837430, seconds: 1.78, rays_per_s: 470851, covered_px: 808, region_px: 23}
  - {view: 3, rays: 862654, seconds: 0.80, rays_per_s: 1082984, covered_px: 808, region_px: 73}
