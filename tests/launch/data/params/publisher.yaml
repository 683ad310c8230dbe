# demo_publisher parameters for the launch tests
payload_bytes: 4KiB
frame_id: test
