#!/usr/bin/env python3
"""The knee's flexion axis seen by two vendor sensors (thigh, shank), independent of twistmocap's
readers and calibration (docs/real-data.md). Standard library only.

For every sample where the thigh→shank rotation, relative to the still start (first second), is
larger than --min-deg, the axis of that rotation (in the shank sensor's frame) is taken; their
mean is the hinge axis. Seen in the earth frame at the start it gives
  - its tilt from horizontal: ~0 when the start is a real N-pose (knee axis horizontal);
    a one-pose calibration turns this tilt into varus/valgus cross-talk (≈ sin(tilt) · flexion);
  - the subject's forward direction implied by it (⊥ the axis, horizontal; two candidates 180°
    apart), to compare with a heading from a sensor axis (--heading-from).

usage: knee_hinge_axis.py THIGH_FILE SHANK_FILE [--min-deg 25]
Files: Xsens MT Manager .txt (Mat[r][c] or Quat_q0..3) or Xsens DOT .csv (Quat_W..Z).
"""
import math
import sys


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)


def conj(q):
    return (q[0], -q[1], -q[2], -q[3])


def rotate(q, v):
    return qmul(qmul(q, (0.0,) + tuple(v)), conj(q))[1:]


def from_matrix(m):
    # Shepperd's method, well conditioned for every rotation.
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = 2 * math.sqrt(1 + tr)
        return (s / 4, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s)
    i = max(range(3), key=lambda k: m[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + m[i][i] - m[j][j] - m[k][k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[0] = (m[k][j] - m[j][k]) / s
    q[1 + i] = s / 4
    q[1 + j] = (m[j][i] + m[i][j]) / s
    q[1 + k] = (m[k][i] + m[i][k]) / s
    return tuple(q)


def read(path):
    """{stamp: earth_R_sensor} — MT: PacketCounter; DOT: SampleTimeFine."""
    lines = open(path, encoding="utf-8", errors="replace").read().splitlines()
    mt = any(l.startswith("//") for l in lines[:10])
    sep = "\t" if mt else ","
    i = next(k for k, l in enumerate(lines) if l.startswith("PacketCounter"))
    head = [h.strip() for h in lines[i].split(sep)]
    col = {h: n for n, h in enumerate(head)}
    out = {}
    for l in lines[i + 1:]:
        f = l.split(sep)
        if len(f) < len(head):
            continue
        if "Mat[1][1]" in col:
            q = from_matrix([[float(f[col[f"Mat[{r}][{c}]"]]) for c in (1, 2, 3)] for r in (1, 2, 3)])
        elif "Quat_q0" in col:
            q = tuple(float(f[col[f"Quat_q{k}"]]) for k in range(4))
        else:
            q = tuple(float(f[col["Quat_" + a]]) for a in "WXYZ")
        key = int(f[col["PacketCounter"]]) if mt else int(f[col["SampleTimeFine"]])
        out[key] = q
    return out, (100 if mt else 1_000_000)  # ticks per second of the key (MT: assume 100 Hz)


def main():
    args = sys.argv[1:]
    min_deg = 25.0
    if "--min-deg" in args:
        k = args.index("--min-deg")
        min_deg = float(args[k + 1])
        del args[k:k + 2]
    (thigh, per_s), (shank, _) = read(args[0]), read(args[1])
    ts = sorted(set(thigh) & set(shank))
    start = [t for t in ts if t - ts[0] < per_s]
    t0 = start[-1]
    rel0 = qmul(conj(thigh[t0]), shank[t0])
    axes = []
    for t in ts:
        d = qmul(conj(rel0), qmul(conj(thigh[t]), shank[t]))  # in the shank frame at the start
        if d[0] < 0:
            d = tuple(-x for x in d)
        if 2 * math.degrees(math.acos(min(1.0, d[0]))) < min_deg:
            continue
        n = math.sqrt(d[1] ** 2 + d[2] ** 2 + d[3] ** 2)
        a = [x / n for x in d[1:]]
        if axes and sum(p * q for p, q in zip(a, axes[0])) < 0:
            a = [-x for x in a]
        axes.append(a)
    if not axes:
        sys.exit(f"no sample with a knee angle above {min_deg} deg")
    mean = [sum(a[k] for a in axes) for k in range(3)]
    n = math.sqrt(sum(x * x for x in mean))
    mean = [x / n for x in mean]
    off = sorted(math.degrees(math.acos(max(-1.0, min(1.0, sum(p * q for p, q in zip(a, mean)))))) for a in axes)
    median, p90 = off[len(off) // 2], off[int(0.9 * (len(off) - 1))]
    e = rotate(shank[t0], mean)
    tilt = math.degrees(math.asin(min(1.0, abs(e[2]))))
    lat = math.degrees(math.atan2(e[1], e[0]))
    fwd = [(lat + 90 + 180) % 360 - 180, (lat - 90 + 180) % 360 - 180]
    print(f"{len(axes)} samples with a knee angle > {min_deg:g} deg; their axes within {median:.1f} deg (median), "
          f"{p90:.1f} deg (90 %) of the mean")
    print(f"hinge axis in the shank sensor frame: ({mean[0]:.3f}, {mean[1]:.3f}, {mean[2]:.3f})")
    print(f"tilt from horizontal at the start: {tilt:.1f} deg")
    print(f"forward direction it implies (earth yaw): {fwd[0]:.1f} or {fwd[1]:.1f} deg")


if __name__ == "__main__":
    main()
