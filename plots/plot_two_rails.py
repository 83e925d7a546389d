#!/usr/bin/env python3
"""One- vs two-rail comparison (docs/two-rails.md): reads the studies written by
scripts/two-rails.sh (OUT/rails-1/ and OUT/rails-2/: percentiles.csv, realisations.csv), prints
markdown tables of P50 / P95 of the wheel-unloading metrics per speed, rail count and settlement,
and the paired per-realisation comparison (realisation k has the same vertical irregularity in
both runs), and draws P50 and P95 (and the P5-P95 band) against settlement: one row per
speed, one panel per metric, one colour per rail count.

usage: plot_two_rails.py OUT [--png-dir DIR]
"""
import argparse
import csv
import math
import os
import statistics
import sys

RAILS = [1, 2]
METRICS = [
    ("wheel_load_reduction", "wheel load reduction (P₀ − P)/P₀, 20 Hz"),
    ("wheel_load_reduction_raw", "wheel load reduction (P₀ − P)/P₀, raw"),
    ("wheelset_unloading", "wheelset rate ΔP/P̄ (GB 5599-85), 20 Hz"),
]
FIGURE = "two_rails_wheel_unloading.png"


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def load(out):
    pct = {}  # (rails, speed, metric) -> sorted [(settlement, p50, p95, p05, n)]
    real = {}  # (rails, speed, settlement, realisation) -> row of realisations.csv
    for rails in RAILS:
        d = os.path.join(out, f"rails-{rails}")
        p = os.path.join(d, "percentiles.csv")
        if not os.path.exists(p):
            sys.exit(f"plot_two_rails.py: {p} missing (run scripts/two-rails.sh)")
        for r in read_rows(p):
            key = (rails, float(r["speed_kmh"]), r["metric"])
            pct.setdefault(key, []).append(
                (float(r["settlement_mm"]), float(r["p50"]), float(r["p95"]),
                 float(r["p05"]), int(r["n"])))
        for r in read_rows(os.path.join(d, "realisations.csv")):
            if r["status"] != "ok":
                continue
            real[(rails, float(r["speed_kmh"]), float(r["settlement_mm"]),
                  int(r["realisation"]))] = r
    for v in pct.values():
        v.sort()
    return pct, real


def fmt(v):
    return "nan" if math.isnan(v) else f"{v:.3f}"


def tables(pct, real, speeds):
    for speed in speeds:
        for metric, label in METRICS:
            rows = {rl: {r[0]: r for r in pct.get((rl, speed, metric), [])} for rl in RAILS}
            settlements = sorted(set(rows[1]) | set(rows[2]))
            if not settlements:
                continue
            print(f"\n**{speed:g} km/h, {label}**: P50 / P95 per settlement\n")
            print("| rails | " + " | ".join(f"{s:g} mm" for s in settlements) + " |")
            print("|---|" + "---|" * len(settlements))
            for rl in RAILS:
                if not rows[rl]:
                    print(f"| {rl} | " + " | ".join(
                        "0 (by construction)" for _ in settlements) + " |")
                    continue
                cells = [f"{fmt(rows[rl][s][1])} / {fmt(rows[rl][s][2])}" if s in rows[rl]
                         else "—" for s in settlements]
                print(f"| {rl} | " + " | ".join(cells) + " |")
    # Paired: the same realisation k in both runs (same vertical profile; the two-rail run adds
    # the cross-level). Median of (two − one) and how often two > one, per case.
    print("\n**Paired per realisation** (two rails − one rail, same k): median difference of "
          "wheel_load_reduction, share of realisations where the two-rail value is larger, "
          "median wheelset_unloading / wheel_load_reduction of the two-rail run\n")
    print("| km/h | mm | n | median Δ wheel_load_reduction | two > one | median Δ raw | "
          "median rate / reduction |")
    print("|---|---|---|---|---|---|---|")
    cases = sorted({(k[1], k[2]) for k in real if k[0] == 2})
    for speed, settlement in cases:
        d, draw, ratio, larger = [], [], [], 0
        for (rl, sp, st, k), r2 in real.items():
            if rl != 2 or sp != speed or st != settlement:
                continue
            r1 = real.get((1, sp, st, k))
            if r1 is None:
                continue
            a2, a1 = float(r2["wheel_load_reduction"]), float(r1["wheel_load_reduction"])
            d.append(a2 - a1)
            larger += a2 > a1
            draw.append(float(r2["wheel_load_reduction_raw"]) -
                        float(r1["wheel_load_reduction_raw"]))
            if a2 > 0:
                ratio.append(float(r2["wheelset_unloading"]) / a2)
        if d:
            print(f"| {speed:g} | {settlement:g} | {len(d)} | {statistics.median(d):+.4f} | "
                  f"{larger}/{len(d)} | {statistics.median(draw):+.4f} | "
                  f"{statistics.median(ratio):.3f} |")


def draw(pct, speeds, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(speeds), len(METRICS), figsize=(4.4 * len(METRICS),
                                                                 3.3 * len(speeds)),
                             squeeze=False)
    colours = {1: "C0", 2: "C3"}
    names = {1: "one rail", 2: "two rails"}
    for i, speed in enumerate(speeds):
        for j, (metric, label) in enumerate(METRICS):
            ax = axes[i][j]
            for rl in RAILS:
                rows = pct.get((rl, speed, metric), [])
                if not rows:
                    ax.plot([], [], "-", color=colours[rl], label=f"{names[rl]}: 0 by construction")
                    continue
                s = [r[0] for r in rows]
                ax.fill_between(s, [r[3] for r in rows], [r[2] for r in rows],
                                color=colours[rl], alpha=0.15, lw=0)
                ax.plot(s, [r[1] for r in rows], "-o", color=colours[rl], ms=3,
                        label=f"{names[rl]} P50")
                ax.plot(s, [r[2] for r in rows], "--s", color=colours[rl], ms=3, lw=1,
                        label=f"{names[rl]} P95 (band P5-P95)")
            ax.set_title(f"{speed:g} km/h: {label}", fontsize=9)
            ax.set_xlabel("settlement of pier 4, mm")
            ax.set_ylim(0, 1.15 * max([r[2] for rl in RAILS
                                          for r in pct.get((rl, speed, metric), [])] or [1.0]))
            ax.grid(True, lw=0.3)
            if i == 0:
                ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=100, format="png")
    print(f"\nwrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--png-dir", default=None, help="where the figure goes (default: OUT)")
    a = ap.parse_args()
    pct, real = load(a.out)
    speeds = sorted({k[1] for k in pct})
    tables(pct, real, speeds)
    draw(pct, speeds, os.path.join(a.png_dir or a.out, FIGURE))


if __name__ == "__main__":
    main()
