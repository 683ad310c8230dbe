payload_bytes: 4KiB
rate_hzz: 10
