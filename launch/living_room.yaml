# The living-room exhibit (configs/exhibits/living_room.yaml) as it runs on the pyramid: the
# synthetic cameras loop the exhibit's timeline live at 30 Hz, the views follow the tracked eyes,
# and the compositor shows the cross layout in a window (fullscreen on the pyramid's screen with
# display:=fullscreen). Headless with PNGs: display:=headless output_dir:=views (a folder you choose)
# The reflection tracer holds a 33 ms frame budget with its quality governor on the exhibit's
# speed-accuracy front (docs/perf/governor.md); frame_budget_ms:=0 turns it off (the fronts are
# per method: configs/exhibits/fronts/living_room_<method>.yaml).
#   holo launch launch/living_room.yaml
#   holo launch launch/living_room.yaml method:=ibl frame_budget_ms:=0 display:=fullscreen
launch:
  - arg: {name: method, default: "ours", description: "ours | ibl | ssrt | mcpt"}
  - arg: {name: display, default: "window", description: "headless | window | fullscreen | per_monitor"}
  - arg: {name: layout, default: "cross", description: "cross (one screen) | four_monitor"}
  - arg: {name: output_dir, default: ""}
  - arg: {name: eye_tracking, default: "true"}
  - arg: {name: frame_budget_ms, default: "33", description: "the tracer's frame-time budget (0 = governor off)"}
  - include:
      file: synthetic.yaml
      args:
        exhibit: "$(dirname)/../configs/exhibits/living_room.yaml"
        loop: "true"
        merge_deadline_ms: "40"
        merge_sync: "stamp"
        pace_topic: "tracer/views"   # the cameras wait for the back end (docs/performance.md: paced vs unpaced)
        method: "$(var method)"
        display: "$(var display)"
        layout: "$(var layout)"
        output_dir: "$(var output_dir)"
        eye_tracking: "$(var eye_tracking)"
        frame_budget_ms: "$(var frame_budget_ms)"
        governor_front: "$(dirname)/../configs/exhibits/fronts/living_room_$(var method).yaml"
