#!/usr/bin/env python3
"""Plots an `omnimeter track --out` CSV as SVG: pixel error (feature - goal) and measurement error
(|measured - true| of the reference point) over time; frames without a lock shaded.

    plot_tracking_csv.py points.csv out.svg [title]

No third-party packages (plain SVG text)."""
import csv
import math
import sys


def main():
    src, dst = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else src
    rows = list(csv.DictReader(open(src)))
    t = [float(r["t_s"]) for r in rows]
    t0, t1 = min(t), max(t)
    W, H, L, R, T, G = 760, 420, 70, 20, 40, 40
    ph = (H - T - G - 40) / 2

    def x(v):
        return L + (v - t0) / (t1 - t0 or 1) * (W - L - R)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W/2}" y="18" text-anchor="middle" font-size="13">{title}</text>']
    panels = [("pixel_err_px", "pixel error [px] (log)", True),
              ("err_mm", "measurement error [mm]", False)]
    for i, (key, label, log) in enumerate(panels):
        top = T + i * (ph + G)
        vals = [(tt, float(r[key])) for tt, r in zip(t, rows) if r[key] not in ("", None)]
        out.append(f'<rect x="{L}" y="{top}" width="{W-L-R}" height="{ph}" fill="none" '
                   f'stroke="#888"/>')
        for tt, r in zip(t, rows):
            if r["state"] != "tracking":
                out.append(f'<rect x="{x(tt):.1f}" y="{top}" width="{max(1.0,(W-L-R)/len(t)):.1f}" '
                           f'height="{ph}" fill="#fde0dd" stroke="none"/>')
        if not vals:
            continue
        if log:
            lo, hi = -2.0, max(1.0, math.ceil(math.log10(max(v for _, v in vals) + 1e-9)))
            f = lambda v: math.log10(max(v, 10 ** lo))
        else:
            lo, hi = 0.0, max(v for _, v in vals) * 1.05 or 1.0
            f = lambda v: v
        y = lambda v: top + ph - (f(v) - lo) / (hi - lo) * ph
        ticks = [10 ** k for k in range(int(lo), int(hi) + 1)] if log else \
            [hi * k / 4 for k in range(5)]
        for tv in ticks:
            out.append(f'<line x1="{L-4}" x2="{W-R}" y1="{y(tv):.1f}" y2="{y(tv):.1f}" '
                       f'stroke="#eee"/>')
            out.append(f'<text x="{L-6}" y="{y(tv)+4:.1f}" text-anchor="end">{tv:g}</text>')
        pts = " ".join(f"{x(tt):.1f},{y(v):.1f}" for tt, v in vals)
        out.append(f'<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="1"/>')
        out.append(f'<text x="{L}" y="{top-4}">{label}</text>')
    for k in range(6):
        tv = t0 + (t1 - t0) * k / 5
        out.append(f'<text x="{x(tv):.1f}" y="{H-22}" text-anchor="middle">{tv:.1f}</text>')
    out.append(f'<text x="{W/2}" y="{H-6}" text-anchor="middle">time [s] '
               f'(shaded: not locked)</text>')
    out.append("</svg>")
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
