#!/usr/bin/env python3
"""Stores generate.mjs's messages (messages.json: topic, type, time in ns and
the CDR bytes @foxglove/rosmsg2-serialization wrote) in a rosbag2 SQLite
bag, recording_db3/recording_db3_0.db3 with its metadata.yaml, through
Python's sqlite3 (the tables rosbag2_storage_default_plugins creates in
ROS 2 Humble: schema, metadata, topics, messages with its timestamp index).
The same bytes as recording.mcap's, so the two bags differ only in their
container.

  python3 make_db3.py [small]   (after node generate.mjs [--small]; removes messages.json)
"""
import base64
import json
import os
import sqlite3
import sys

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), *sys.argv[1:2])


def main():
    with open(os.path.join(HERE, "messages.json")) as f:
        messages = json.load(f)
    folder = os.path.join(HERE, "recording_db3")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "recording_db3_0.db3")
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.executescript("""
        CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
        CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
        CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                            serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
        CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
                              data BLOB NOT NULL);
        CREATE INDEX timestamp_idx ON messages (timestamp ASC);
    """)
    db.execute("INSERT INTO schema VALUES (3, 'humble')")
    topics = {}
    for m in messages:
        if m["topic"] not in topics:
            topics[m["topic"]] = len(topics) + 1
            db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (topics[m["topic"]], m["topic"], m["type"]))
    for m in messages:
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (topics[m["topic"]], int(m["ns"]), base64.b64decode(m["data"])))
    db.commit()
    db.close()
    start = min(int(m["ns"]) for m in messages)
    end = max(int(m["ns"]) for m in messages)
    counts = {t: sum(1 for m in messages if m["topic"] == t) for t in topics}
    types = {m["topic"]: m["type"] for m in messages}
    with open(os.path.join(folder, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n")
        f.write(f"  duration:\n    nanoseconds: {end - start}\n  starting_time:\n    nanoseconds_since_epoch: {start}\n")
        f.write(f"  message_count: {len(messages)}\n  topics_with_message_count:\n")
        for t in topics:
            f.write(f"    - topic_metadata:\n        name: {t}\n        type: {types[t]}\n"
                    f"        serialization_format: cdr\n        offered_qos_profiles: \"\"\n"
                    f"      message_count: {counts[t]}\n")
        f.write("  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n"
                "    - recording_db3_0.db3\n")
    os.remove(os.path.join(HERE, "messages.json"))
    print(f"{path}: {len(messages)} messages on {len(topics)} topics")


if __name__ == "__main__":
    main()
