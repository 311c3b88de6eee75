#!/usr/bin/env python3
"""`process SESSION` against the live skeletons, independently of the C++ comparison in
`process`: the live Skeleton messages as decoded by @mcap/core (mcap_summary.mjs --samples),
the process output read as CSV by its header. Every fully valid live frame (calibrated with the
last recorded calibration in force, every segment valid and fresh, every joint's position and
angles valid, every reading interpolated: oldest_sensor_stamp_ns >= frame_stamp_ns) must appear
in the CSV with the same poses and angles within TOL.

usage: compare_process.py SUMMARY.json PROCESS.csv [--tol 1e-9] [--min-frames 40]"""
import argparse
import csv
import json
import sys

ap = argparse.ArgumentParser()
ap.add_argument("summary")
ap.add_argument("csv")
ap.add_argument("--tol", type=float, default=1e-9)
ap.add_argument("--min-frames", type=int, default=40)
a = ap.parse_args()
d = json.load(open(a.summary))
ch = d["channels"]
skeletons = ch["/twistmocap/skeleton"]["samples"]
assert len(skeletons) == ch["/twistmocap/skeleton"]["messages"], "raise --samples: not every skeleton in the summary"
cals = [c for c in ch["/twistmocap/calibration"]["samples"] if any(s["status"] == 2 for s in c["segments"])]
# int64 stamps beyond 2^53 come as strings from the JSON summary.
cal = max(cals, key=lambda c: int(c["stamp_ns"]))

with open(a.csv) as f:
    rows = list(csv.reader(f))
h = rows[0]
col = {n: i for i, n in enumerate(h)}
segments = [n[:-3] for n in h if n.endswith("_qw")]
seg_set = set(segments)
joints = [n[:-4] for n in h if n.endswith("_x_m") and n[:-4] not in seg_set]
first_angle = col[joints[-1] + "_z_m"] + 1
by_t = {int(r[0]): r for r in rows[1:]}
assert len(segments) == 15 and len(joints) == 14, (len(segments), len(joints))


def fully_valid(k):
    return (k["calibrated"] and int(k["oldest_sensor_stamp_ns"]) >= int(k["frame_stamp_ns"])
            and int(k["fusion_publish_stamp_ns"]) >= int(cal["stamp_ns"])
            and all(s["valid"] and not s["stale"] for s in k["segments"])
            and all(j["isb_valid"] and j["position_valid"] for j in k["joints"]))


worst, compared, missing = 0.0, 0, 0
for k in skeletons:
    if not fully_valid(k):
        continue
    r = by_t.get(int(k["frame_stamp_ns"]))
    if r is None:
        missing += 1
        continue
    v = lambda name: float(r[col[name]])
    for i, s in enumerate(segments):
        q, p = k["segments"][i]["world_r_segment"], k["segments"][i]["world_p_segment"]
        qc = [v(s + "_q" + c) for c in "wxyz"]
        ql = [q[c] for c in "wxyz"]
        dq = min(max(abs(x - y) for x, y in zip(qc, ql)), max(abs(x + y) for x, y in zip(qc, ql)))
        dp = max(abs(v(s + "_" + c + "_m") - p[c]) for c in "xyz")
        worst = max(worst, dq, dp)
    for j, name in enumerate(joints):
        J = k["joints"][j]
        worst = max(worst, max(abs(v(name + "_" + c + "_m") - J["world_p_joint"][c]) for c in "xyz"))
        base = first_angle + 5 * j
        for c, key in enumerate(("isb_first_deg", "isb_second_deg", "isb_third_deg")):
            worst = max(worst, abs(float(r[base + c]) - J[key]))
        if (name + "_inter_segment_deg") in col:
            worst = max(worst, abs(v(name + "_inter_segment_deg") - J["inter_segment_deg"]))
    compared += 1
print(f"process vs live: {compared} fully valid live frames compared, {missing} missing from the CSV, "
      f"max difference {worst:.3g}")
ok = compared >= a.min_frames and missing == 0 and worst <= a.tol
if not ok:
    print("FAIL: expected >= %d frames, none missing, max difference <= %g" % (a.min_frames, a.tol))
sys.exit(0 if ok else 1)
