# bag_player in place of a camera driver: its topics come from the bag, so the launch file
# declares what it writes (`writes:`) for the checks. tests/launch/run_test.cpp plays a real bag
# through it (bag:=FILE); --check needs no bag.
launch:
  - arg: {name: bag, default: "$(dirname)/no_bag_needed_for_check.mcap"}
  - topic: {name: cam0/rgbd, type: holo/RgbdFrame, slot_size: 2MiB}
  - node: {name: sink, executable: launch_test_rgbd_sink, remap: ["rgbd:=cam0/rgbd"], lockstep: true}
  - node:
      name: player
      executable: bag_player
      params: {input: $(var bag), lockstep: true, wait_for_readers: 1}
      writes: [cam0/rgbd: holo/RgbdFrame]
      on_exit: shutdown
