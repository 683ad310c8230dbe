# The speed-accuracy front of reflection_tracer's quality governor (frame_budget_ms, governor_front):
# levels cheapest first, each costlier and more accurate than the one before. cpu_ms: the tracer's CPU ms
# per frame in holo eval's lockstep runs (the governor uses only the ratios between levels); frame_ms: its
# median frame time there (wall, with the waits for readers); error: MSE in the dynamic region against the
# ground truth. Written by holo eval --export-front; do not edit by hand, re-run the sweep.
exhibit: living_room
method: ours
source: "holo eval --profile governor_front, then holo eval --profile governor_front --export-front configs/exhibits/fronts/living_room_ours.yaml; commit 1d72135324e743fcfbe2c5dacbdc89f458a06f2e, AMD EPYC, 2 cores"
levels:
  - {render_scale: 0.5, supersample: 1, frame_ms: 141.440, cpu_ms: 17.65, error: 0.081635}
  - {render_scale: 0.625, supersample: 1, frame_ms: 122.280, cpu_ms: 19.41, error: 0.0816301}
  - {render_scale: 0.75, supersample: 1, frame_ms: 135.820, cpu_ms: 21.18, error: 0.0762478}
  - {render_scale: 0.75, supersample: 2, frame_ms: 148.210, cpu_ms: 42.94, error: 0.0758711}
  - {render_scale: 1, supersample: 3, frame_ms: 366.180, cpu_ms: 116.47, error: 0.075179}
