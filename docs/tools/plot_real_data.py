#!/usr/bin/env python3
"""Line plots of skeleton-CSV angle columns as SVG (no matplotlib: python3 standard library only).

  plot_real_data.py OUT.svg TITLE FILE:COLUMN:LABEL [FILE:COLUMN:LABEL ...]

Each series is one angle column of a `twistmocap process` skeleton CSV against time; frames in the
calibration phase are shaded. Used for docs/img/real_*.svg (commands in docs/real-data.md).
"""
import csv
import sys

W, H = 760, 330
L, R, T, B = 60, 170, 36, 42  # margins
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]


def read(path, column):
    t, v, calib = [], [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t.append(int(row["t_ns"]) * 1e-9)
            v.append(float(row[column]))
            calib.append(row["calibration_phase"] == "1")
    return t, v, calib


def nice_step(span):
    for s in (1, 2, 5, 10, 20, 25, 50, 100):
        if span / s <= 8:
            return s
    return 200


def main():
    out, title, specs = sys.argv[1], sys.argv[2], sys.argv[3:]
    series = []
    for spec in specs:
        path, column, label = spec.rsplit(":", 2)
        series.append((label,) + read(path, column))
    t0 = min(s[1][0] for s in series)
    t1 = max(s[1][-1] for s in series)
    vmin = min(min(s[2]) for s in series)
    vmax = max(max(s[2]) for s in series)
    step = nice_step(vmax - vmin)
    vmin = step * (vmin // step)
    vmax = step * (-(-vmax // step))
    x = lambda t: L + (t - t0) / (t1 - t0) * (W - L - R)
    y = lambda v: T + (vmax - v) / (vmax - vmin) * (H - T - B)
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{W / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>']
    # calibration phase of the first series
    _, ts, _, cal = series[0]
    ce = max((t for t, c in zip(ts, cal) if c), default=None)
    if ce is not None:
        o.append(f'<rect x="{x(t0):.1f}" y="{T}" width="{x(ce) - x(t0):.1f}" height="{H - T - B}" fill="#eeeeee"/>')
        o.append(f'<text x="{x(t0) + 4:.1f}" y="{T + 14}" fill="#777">calibration (one pose)</text>')
    v = vmin
    while v <= vmax + 1e-9:
        o.append(f'<line x1="{L}" x2="{W - R}" y1="{y(v):.1f}" y2="{y(v):.1f}" stroke="#ddd"/>')
        o.append(f'<text x="{L - 6}" y="{y(v) + 4:.1f}" text-anchor="end">{v:g}</text>')
        v += step
    ts_step = nice_step(t1 - t0)
    t = ts_step * (-(-t0 // ts_step))
    while t <= t1:
        o.append(f'<line x1="{x(t):.1f}" x2="{x(t):.1f}" y1="{H - B}" y2="{H - B + 4}" stroke="black"/>')
        o.append(f'<text x="{x(t):.1f}" y="{H - B + 17}" text-anchor="middle">{t:g}</text>')
        t += ts_step
    o.append(f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>')
    o.append(f'<text x="{(L + W - R) / 2}" y="{H - 8}" text-anchor="middle">time [s]</text>')
    o.append(f'<text x="16" y="{(T + H - B) / 2}" text-anchor="middle" transform="rotate(-90 16 {(T + H - B) / 2})">angle [deg]</text>')
    for i, (label, ts, vs, _) in enumerate(series):
        c = COLORS[i % len(COLORS)]
        pts = " ".join(f"{x(a):.1f},{y(b):.1f}" for a, b in zip(ts, vs))
        o.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="1.5"/>')
        ly = T + 16 + 18 * i
        o.append(f'<line x1="{W - R + 10}" x2="{W - R + 30}" y1="{ly - 4}" y2="{ly - 4}" stroke="{c}" stroke-width="2"/>')
        o.append(f'<text x="{W - R + 34}" y="{ly}">{label}</text>')
    o.append("</svg>")
    with open(out, "w") as f:
        f.write("\n".join(o) + "\n")


if __name__ == "__main__":
    main()
