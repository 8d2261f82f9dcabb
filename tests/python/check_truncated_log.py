#!/usr/bin/env python3
"""Interoperability of a cut log: the Python `mcap` stream reader, reading a wvbi log cut short
(no summary, the last record incomplete), yields every channel up to about the cut: for each
channel the messages it decodes (with mcap-ros2-support) are the first ones of the complete log,
in order, and the channel's last one is within `tolerance_ns` of the latest message of any
channel (the writer's time window).

usage: check_truncated_log.py CUT.mcap EXPECTED.json

EXPECTED.json (written by tests/interop_python.rs):
  {"tolerance_ns": N, "channels": {topic: [log time of every message of the complete log]}}
"""
import json
import struct
import sys

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory


def main():
    cut_path, expected_path = sys.argv[1], sys.argv[2]
    with open(expected_path) as f:
        expected = json.load(f)
    schemas, channels = {}, {}
    times = {topic: [] for topic in expected["channels"]}
    decoders = {}
    factory = DecoderFactory()
    stopped = None
    with open(cut_path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    channel = channels[record.channel_id]
                    if channel.topic not in times:
                        continue
                    if record.channel_id not in decoders:
                        decoders[record.channel_id] = factory.decoder_for(
                            channel.message_encoding, schemas[channel.schema_id]
                        )
                    decoders[record.channel_id](record.data)  # must decode
                    times[channel.topic].append(record.log_time)
        # The stream reader's errors at the cut: where the last record ends mid-field it is
        # struct's (unpack of a short read), not an McapError.
        except (McapError, EOFError, ValueError, struct.error) as e:
            stopped = f"{type(e).__name__}: {e}"
    failures = []
    ends = [t[-1] for t in times.values() if t]
    if not ends:
        failures.append("no message read at all")
    latest = max(ends) if ends else 0
    for topic, full in expected["channels"].items():
        got = times[topic]
        if not got:
            failures.append(f"{topic}: no message before the cut")
            continue
        if got != full[: len(got)]:
            failures.append(f"{topic}: the {len(got)} messages read are not the first ones of the complete log")
        if got[-1] < latest - expected["tolerance_ns"]:
            failures.append(
                f"{topic}: ends at {got[-1]} ns, {(latest - got[-1]) / 1e9:.3f} s before the latest message read ({latest} ns)"
            )
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    span = ", ".join(f"{t} {len(v)}" for t, v in sorted(times.items()))
    print(f"check_truncated_log: {cut_path}: every channel up to {latest} ns (reader stopped: {stopped}); messages: {span}")


if __name__ == "__main__":
    main()
