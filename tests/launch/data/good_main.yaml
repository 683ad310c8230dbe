# A good launch file using every feature: args, include with args, params file, inline params,
# remaps as list and map, respawn keys.
launch:
  - arg: {name: rate, default: "50"}
  - include: {file: good_included.yaml, args: {topic: t/pattern}}
  - node:
      name: publisher
      executable: demo_publisher
      params_file: params/publisher.yaml
      params: {rate_hz: $(var rate)}
      remap: {out: t/pattern}
      respawn: true
      respawn_delay_s: 0.2
      respawn_max_delay_s: 2
      respawn_max: 3
      respawn_window_s: 30
      wait_ready: true
      ready_timeout_s: 5
      log_level: info
