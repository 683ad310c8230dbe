#!/usr/bin/env python3
"""An independent Foxglove WebSocket client (protocol foxglove.websocket.v1, written here from the
spec at https://github.com/foxglove/ws-protocol, not from this project's code) on the PyPI
`websockets` package, decoding what it receives with `mcap-ros2-support`'s CDR decoder from the
channel's advertised ros2msg schema.

Modes:
  decode  connect, check serverInfo, send one malformed message (expects an error status and the
          connection to stay up), wait until every --topic is advertised with encoding cdr and
          schemaEncoding ros2msg, subscribe, and write for each topic the first --frames messages
          it decodes into --out:
            <n>.txt  key=value lines (schema, header stamp/frame_id, Image: width height encoding
                     step is_bigendian; PointCloud2: width height point_step row_step fields;
                     NodeTiming: node, steps, step_ms, total_ms; subscription id and timestamp)
            <n>.bin  the data array (Image, PointCloud2)
          with n = <topic with / as _>.<k>. Exit 0 when all arrived before --timeout.
  slow    connect, subscribe to every --topic, then stop reading (a client on a stalled link):
          holds the connection until --timeout, exit 0.
  count   subscribe to every --topic and count Message Data frames for --timeout seconds; write
          count=<n> to --out/count.txt; exit 0 when n >= --frames.
"""
import argparse
import asyncio
import json
import os
import struct
import sys
import time

import websockets
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory

SUBPROTOCOL = "foxglove.websocket.v1"


def log(*a):
    print("fox_client:", *a, flush=True)


async def recv(ws, deadline):
    left = deadline - time.monotonic()
    if left <= 0:
        raise TimeoutError("deadline passed")
    return await asyncio.wait_for(ws.recv(), timeout=left)


async def advertised(ws, topics, deadline):
    """Reads text messages until every topic is advertised; returns {topic: channel}."""
    channels = {}
    info = None
    while not all(t in channels for t in topics):
        m = await recv(ws, deadline)
        if isinstance(m, bytes):
            continue
        j = json.loads(m)
        if j.get("op") == "serverInfo":
            info = j
        elif j.get("op") == "advertise":
            for c in j["channels"]:
                channels[c["topic"]] = c
        elif j.get("op") == "status":
            log("status", j)
    return info, channels


def decode_one(ch, factory, payload):
    schema = Schema(id=ch["id"], name=ch["schemaName"], encoding=ch["schemaEncoding"],
                    data=ch["schema"].encode())
    dec = factory.decoder_for(ch["encoding"], schema)
    if dec is None:
        raise RuntimeError(f"no decoder for {ch['topic']}: {ch['encoding']}/{ch['schemaEncoding']}")
    return dec(payload)


def describe(ch, msg):
    kv = {"schema": ch["schemaName"], "sec": msg.header.stamp.sec, "nanosec": msg.header.stamp.nanosec,
          "frame_id": msg.header.frame_id}
    data = None
    if ch["schemaName"] == "sensor_msgs/msg/Image":
        kv.update(width=msg.width, height=msg.height, encoding=msg.encoding, step=msg.step,
                  is_bigendian=msg.is_bigendian, bytes=len(msg.data))
        data = bytes(msg.data)
    elif ch["schemaName"] == "sensor_msgs/msg/PointCloud2":
        kv.update(width=msg.width, height=msg.height, point_step=msg.point_step, row_step=msg.row_step,
                  is_dense=int(msg.is_dense), bytes=len(msg.data),
                  fields=",".join(f"{f.name}:{f.offset}:{f.datatype}:{f.count}" for f in msg.fields))
        data = bytes(msg.data)
    elif ch["schemaName"] == "holo_msgs/msg/NodeTiming":
        kv.update(node=msg.node, steps=",".join(msg.step_names),
                  step_ms=",".join(repr(float(x)) for x in msg.step_ms), total_ms=repr(float(msg.total_ms)))
    return kv, data


async def refused_without_subprotocol(url, timeout):
    """A client that does not offer foxglove.websocket.v1 must be refused at the handshake."""
    try:
        async with websockets.connect(url, open_timeout=timeout, ping_interval=None) as ws:
            raise RuntimeError(f"connected without the subprotocol (server chose {ws.subprotocol!r})")
    except websockets.exceptions.InvalidHandshake:
        return


async def decode_mode(a):
    deadline = time.monotonic() + a.timeout
    await refused_without_subprotocol(a.url, a.timeout)
    async with websockets.connect(a.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                  open_timeout=a.timeout, ping_interval=None) as ws:
        if ws.subprotocol != SUBPROTOCOL:
            raise RuntimeError(f"server selected subprotocol {ws.subprotocol!r}")
        first = json.loads(await recv(ws, deadline))
        if first.get("op") != "serverInfo" or "capabilities" not in first:
            raise RuntimeError(f"first message is not serverInfo: {first}")
        await ws.send("{not json")
        info, channels = await advertised(ws, a.topic, deadline)
        for t in a.topic:
            c = channels[t]
            if c["encoding"] != "cdr" or c.get("schemaEncoding") != "ros2msg":
                raise RuntimeError(f"{t}: encoding {c['encoding']} / {c.get('schemaEncoding')}")
        subs = {k: channels[t] for k, t in enumerate(a.topic, start=10)}
        await ws.send(json.dumps({"op": "subscribe",
                                  "subscriptions": [{"id": k, "channelId": c["id"]} for k, c in subs.items()]}))
        factory = DecoderFactory()
        got = {k: 0 for k in subs}
        error_status = False
        while not (all(n >= a.frames for n in got.values()) and error_status):
            m = await recv(ws, deadline)
            if isinstance(m, str):
                j = json.loads(m)
                if j.get("op") == "status" and j.get("level") == 2:
                    error_status = True
                continue
            if m[0] != 0x01 or len(m) < 13:
                raise RuntimeError(f"binary message with opcode {m[0]} of {len(m)} bytes")
            sub, ts = struct.unpack_from("<IQ", m, 1)
            if sub not in subs:
                raise RuntimeError(f"message for unknown subscription {sub}")
            if got[sub] >= a.frames:
                continue
            ch = subs[sub]
            kv, data = describe(ch, decode_one(ch, factory, m[13:]))
            kv.update(subscription=sub, timestamp=ts)
            name = f"{ch['topic'].strip('/').replace('/', '_')}.{got[sub]}"
            with open(os.path.join(a.out, name + ".txt"), "w") as f:
                f.writelines(f"{k}={v}\n" for k, v in kv.items())
            if data is not None:
                with open(os.path.join(a.out, name + ".bin"), "wb") as f:
                    f.write(data)
            got[sub] += 1
        log("decoded", {subs[k]["topic"]: n for k, n in got.items()}, "from", first.get("name"))
        with open(os.path.join(a.out, "done.txt"), "w") as f:
            f.write("ok\n")
        # --linger-until FILE: stay subscribed (reading and discarding) until FILE exists, so the
        # test can go on publishing (e.g. until the bridge counted a malformed frame).
        while a.linger_until and not os.path.exists(a.linger_until):
            try:
                await asyncio.wait_for(ws.recv(), timeout=0.05)
            except (TimeoutError, asyncio.TimeoutError):
                pass
            if time.monotonic() > deadline:
                raise TimeoutError(f"{a.linger_until} did not appear")
        # Unsubscribe, then a request the server answers with an error status: it handles client
        # messages in order, so once that status is here no Message Data may follow.
        await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": list(subs)}))
        await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [4000000000]}))
        while True:
            m = await recv(ws, deadline)
            if isinstance(m, str) and json.loads(m).get("op") == "status" and "4000000000" in m:
                break
        quiet_until = time.monotonic() + 0.5
        while time.monotonic() < quiet_until:
            try:
                m = await asyncio.wait_for(ws.recv(), timeout=0.05)
            except (TimeoutError, asyncio.TimeoutError):
                continue
            if isinstance(m, bytes):
                raise RuntimeError("Message Data after unsubscribe")
        log("unsubscribed: no Message Data after it")


async def subscribe_all(ws, topics, deadline):
    _, channels = await advertised(ws, topics, deadline)
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
        {"id": k, "channelId": channels[t]["id"]} for k, t in enumerate(topics)]}))


async def slow_mode(a):
    deadline = time.monotonic() + a.timeout
    # max_queue=1 and a tiny read limit: once one message is buffered, websockets stops reading
    # the socket and the server's send queue for this client grows.
    async with websockets.connect(a.url, subprotocols=[SUBPROTOCOL], max_size=None, max_queue=1,
                                  ping_interval=None, open_timeout=a.timeout) as ws:
        await subscribe_all(ws, a.topic, deadline)
        log("subscribed; not reading any more")
        with open(os.path.join(a.out, "slow_subscribed.txt"), "w") as f:
            f.write("ok\n")
        await asyncio.sleep(max(0.0, deadline - time.monotonic()))


async def count_mode(a):
    deadline = time.monotonic() + a.timeout
    async with websockets.connect(a.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                  ping_interval=None, open_timeout=a.timeout) as ws:
        await subscribe_all(ws, a.topic, deadline)
        n = 0
        try:
            while True:
                m = await recv(ws, deadline)
                if isinstance(m, bytes) and m[0] == 0x01:
                    n += 1
        except (TimeoutError, asyncio.TimeoutError):
            pass
    with open(os.path.join(a.out, "count.txt"), "w") as f:
        f.write(f"count={n}\n")
    log("received", n)
    if n < a.frames:
        sys.exit(1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--url", required=True)
    p.add_argument("--mode", choices=["decode", "slow", "count"], default="decode")
    p.add_argument("--topic", action="append", required=True)
    p.add_argument("--frames", type=int, default=1)
    p.add_argument("--out", required=True)
    p.add_argument("--timeout", type=float, default=30.0)
    p.add_argument("--linger-until", default="")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    try:
        asyncio.run({"decode": decode_mode, "slow": slow_mode, "count": count_mode}[a.mode](a))
    except Exception as e:  # any failure is exit 1 with the reason
        log(f"failed: {type(e).__name__}: {e}")
        sys.exit(1)


if __name__ == "__main__":
    main()
