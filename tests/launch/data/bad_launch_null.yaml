# `launch:` with nothing after it is an error, not an empty launch that runs forever.
launch:
