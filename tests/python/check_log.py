#!/usr/bin/env python3
"""Interoperability: the Python `mcap` reader with `mcap-ros2-support` decodes a wvbi log and
finds the values the Rust writer wrote (bit for bit), the channel metadata, the `wvbi.run`
metadata record and the `run.toml` attachment.

usage: check_log.py LOG.mcap EXPECTED.json

EXPECTED.json (written by tests/interop_python.rs):
  {"run": {...wvbi.run entries...}, "config": "...run.toml text...",
   "channels": {topic: {"schema": name, "metadata": {...}, "times": [ns...],
                        "fields": {field: [value per message, or list per message]}}}}
"""
import json
import struct
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def bits(x):
    return struct.pack("<d", float(x))


def main():
    log_path, expected_path = sys.argv[1], sys.argv[2]
    with open(expected_path) as f:
        expected = json.load(f)
    failures = []
    with open(log_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        for topic, want in expected["channels"].items():
            ch = channels.get(topic)
            if ch is None:
                failures.append(f"{topic}: no such channel")
                continue
            schema = summary.schemas[ch.schema_id]
            if schema.name != want["schema"] or schema.encoding != "ros2msg":
                failures.append(f"{topic}: schema {schema.name}/{schema.encoding}")
            if ch.message_encoding != "cdr":
                failures.append(f"{topic}: message encoding {ch.message_encoding}")
            if dict(ch.metadata) != want["metadata"]:
                failures.append(f"{topic}: metadata {dict(ch.metadata)} != {want['metadata']}")
        got = {t: {"times": [], "fields": {k: [] for k in w["fields"]}} for t, w in expected["channels"].items()}
        for _schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=list(expected["channels"]), log_time_order=True
        ):
            g = got[channel.topic]
            g["times"].append(message.log_time)
            for field in g["fields"]:
                v = getattr(decoded, field)
                g["fields"][field].append([float(x) for x in v] if isinstance(v, (list, tuple)) or hasattr(v, "__len__") else float(v))
        messages = 0
        for topic, want in expected["channels"].items():
            g = got[topic]
            if g["times"] != want["times"]:
                failures.append(f"{topic}: {len(g['times'])} message times differ from the {len(want['times'])} written")
            for field, values in want["fields"].items():
                have = g["fields"][field]
                if len(have) != len(values):
                    failures.append(f"{topic}.{field}: {len(have)} messages, {len(values)} written")
                    continue
                for i, (a, b) in enumerate(zip(have, values)):
                    a_list = a if isinstance(a, list) else [a]
                    b_list = b if isinstance(b, list) else [b]
                    if len(a_list) != len(b_list) or any(bits(x) != bits(y) for x, y in zip(a_list, b_list)):
                        failures.append(f"{topic}.{field} message {i}: {a} != {b}")
                        break
            messages += len(g["times"])
        runs = [m for m in reader.iter_metadata() if m.name == "wvbi.run"]
        if len(runs) != 1 or dict(runs[0].metadata) != expected["run"]:
            failures.append(f"wvbi.run metadata: {[dict(m.metadata) for m in runs]}")
        attachments = [a for a in reader.iter_attachments() if a.name == "run.toml"]
        if len(attachments) != 1 or attachments[0].media_type != "application/toml" or attachments[0].data.decode() != expected["config"]:
            failures.append("run.toml attachment missing or different")
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    print(f"check_log: {len(expected['channels'])} channels, {messages} messages decoded by mcap-ros2-support match bit for bit; wvbi.run and run.toml match")


if __name__ == "__main__":
    main()
