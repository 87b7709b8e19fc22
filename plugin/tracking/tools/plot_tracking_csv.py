#!/usr/bin/env python3
"""Plots an `omnimeter track --out` CSV as SVG: pixel error (feature - goal) and measurement error
(|measured - true| of the reference point) over time; frames without a lock shaded. When the CSV
has the 1-sigma columns (sx_mm, sy_mm, sz_mm), the measurement panel shows the error Sigma_p
predicts: a band up to sqrt(trace Sigma_p) (the predicted rms of |e|, "1 sigma") and a dashed line
at 3 times that (clipped at the panel's top).

    plot_tracking_csv.py points.csv out.svg [title]

No third-party packages (plain SVG text)."""
import csv
import math
import sys


def runs(seq):
    """Splits [(t, value or None)] into runs of consecutive frames with a value (gaps: frames
    without one, e.g. not measured), so that lines are not drawn across them."""
    out, cur = [], []
    for tt, v in seq:
        if v is None:
            if cur:
                out.append(cur)
            cur = []
        else:
            cur.append((tt, v))
    if cur:
        out.append(cur)
    return out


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
        val_runs = runs([(tt, float(r[key]) if r[key] not in ("", None) else None)
                         for tt, r in zip(t, rows)])
        vals = [p for run in val_runs for p in run]
        sig_runs = []
        if key == "err_mm" and "sx_mm" in rows[0]:
            sig_runs = runs([(tt, math.sqrt(sum(float(r[c]) ** 2
                                                for c in ("sx_mm", "sy_mm", "sz_mm")))
                              if r.get("sx_mm") not in ("", None) else None)
                             for tt, r in zip(t, rows)])
        sig = [p for run in sig_runs for p in run]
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
            lo, hi = 0.0, max([v for _, v in vals] + [v for _, v in sig]) * 1.05 or 1.0
            f = lambda v: min(v, hi)
        y = lambda v: top + ph - (f(v) - lo) / (hi - lo) * ph
        for run in sig_runs:
            band = " ".join(f"{x(tt):.1f},{y(v):.1f}" for tt, v in run)
            out.append(f'<polygon points="{x(run[0][0]):.1f},{y(0):.1f} {band} '
                       f'{x(run[-1][0]):.1f},{y(0):.1f}" fill="#d9e8f5" stroke="none"/>')
            dashed = " ".join(f"{x(tt):.1f},{y(3 * v):.1f}" for tt, v in run)
            out.append(f'<polyline points="{dashed}" fill="none" stroke="#7f7f7f" '
                       f'stroke-width="1" stroke-dasharray="4,3"/>')
        ticks = [10 ** k for k in range(int(lo), int(hi) + 1)] if log else \
            [hi * k / 4 for k in range(5)]
        for tv in ticks:
            out.append(f'<line x1="{L-4}" x2="{W-R}" y1="{y(tv):.1f}" y2="{y(tv):.1f}" '
                       f'stroke="#eee"/>')
            out.append(f'<text x="{L-6}" y="{y(tv)+4:.1f}" text-anchor="end">{tv:.3g}</text>')
        for run in val_runs:
            pts = " ".join(f"{x(tt):.1f},{y(v):.1f}" for tt, v in run)
            out.append(f'<polyline points="{pts}" fill="none" stroke="#1f77b4" '
                       f'stroke-width="1"/>')
        out.append(f'<text x="{L}" y="{top-4}">{label}</text>')
        if sig:
            out.append(f'<text x="{W-R}" y="{top-4}" text-anchor="end">band: 1 sigma '
                       f'(sqrt trace Sigma_p); dashed: 3 sigma</text>')
    for k in range(6):
        tv = t0 + (t1 - t0) * k / 5
        out.append(f'<text x="{x(tv):.1f}" y="{H-22}" text-anchor="middle">{tv:.1f}</text>')
    out.append(f'<text x="{W/2}" y="{H-6}" text-anchor="middle">time [s] '
               f'(shaded: not locked)</text>')
    out.append("</svg>")
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
