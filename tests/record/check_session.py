#!/usr/bin/env python3
"""Checks a session file's independent summary (tests/ros2/mcap_summary.mjs, @mcap/core) against
what the publishers said they published. Written apart from the recorder: it reads only the JSON
summary and the publishers' own exit lines.

usage: check_session.py SUMMARY.json --imu N --sensors K --skeletons M [--complete yes|no] [--ros2]
       [--at-least] (counts are lower bounds: a recorder killed before the end)
exit 0 pass, 1 fail (one line per problem)."""
import argparse
import json
import sys

ap = argparse.ArgumentParser()
ap.add_argument("summary")
ap.add_argument("--imu", type=int, required=True)
ap.add_argument("--sensors", type=int, default=15)
ap.add_argument("--skeletons", type=int, required=True)
ap.add_argument("--complete", choices=["yes", "no"], default="yes")
ap.add_argument("--ros2", action="store_true")
ap.add_argument("--at-least", action="store_true")
a = ap.parse_args()
d = json.load(open(a.summary))
problems = []


def need(cond, what):
    if not cond:
        problems.append(what)


need(d["profile"] == "ros2", f"profile {d['profile']!r}, expected 'ros2'")
need(d["complete"] == (a.complete == "yes"), f"complete = {d['complete']}, expected {a.complete}")
need(not d["errors"], f"decode errors: {d['errors'][:3]}")
need("twistmocap/session" in d["metadata"], "no twistmocap/session metadata record")
ch = d["channels"]
for topic, c in ch.items():
    need(c["decoded"] == c["messages"], f"{topic}: {c['decoded']} of {c['messages']} messages decoded")
    need(c["log_time_ordered"], f"{topic}: log times decrease somewhere in file order")
    need(c["sequence_increasing"], f"{topic}: the channel sequence does not rise in file order")


def count_check(topic, expected, keys=None):
    c = ch.get(topic)
    if c is None:
        problems.append(f"no channel {topic}")
        return
    n = c["messages"]
    if a.at_least:
        need(0 < n <= expected, f"{topic}: {n} messages, expected 1..{expected} (published)")
    else:
        need(n == expected, f"{topic}: {n} messages, the publishers counted {expected}")
    pk = c["per_key"]
    if keys is not None:
        need(len(pk) == keys, f"{topic}: {len(pk)} keys, expected {keys}")
    for k, v in pk.items():
        need(v.get("gaps", 0) == 0, f"{topic} key {k}: {v.get('gaps')} sequence numbers missing")
        need(v.get("duplicates", 0) == 0, f"{topic} key {k}: {v.get('duplicates')} duplicates")


count_check("/twistmocap/imu", a.imu, a.sensors)
count_check("/twistmocap/skeleton", a.skeletons, 1)
need(ch.get("/twistmocap/calibration", {}).get("messages", 0) >= 1, "no calibration recorded")
need(ch.get("/twistmocap/status", {}).get("messages", 0) >= 1, "no status recorded")
if a.ros2:
    for t in ("/tf", "/tf_static", "/twistmocap/subject1/joint_states", "/twistmocap/subject1/robot_description"):
        need(ch.get(t, {}).get("messages", 0) >= 1, f"no messages on {t}")
for p in problems:
    print("FAIL:", p)
if not problems:
    imu = ch["/twistmocap/imu"]["messages"]
    print(f"summary ok: {imu} IMU samples, {ch['/twistmocap/skeleton']['messages']} skeletons, "
          f"{len(ch)} channels, complete={d['complete']}")
sys.exit(1 if problems else 0)
