#!/usr/bin/env python3
"""Ratios within ONE bench/run (same machine, same moment) against the performance goals (docs/performance.md).

    /usr/bin/python3 bench/ratios.py DIR      (DIR = the folder of bench/run's JSON files)

- SIMD: every benchmark with a `<double>` and a `<ttb::Batch>` row: rate(Batch)/rate(double),
  goal >= 0.75 x lanes for the passage; the micro-benchmarks show where it is lost.
- Study: BM_Study lanes W vs 1, threads 2 vs 1 (goal >= 1.9) realisations per second.
- Window: BM_CoupledStep/80 (default margin) vs /0 (active track window vs whole track).
- Step form: BM_PassageStep fused:1 vs fused:0 (the fused sweep vs the separate passes).
It only reports (exit 0 whatever the figures; 2 on unreadable input).
"""
import json
import os
import re
import sys


def rows(folder):
    out = {}
    for f in sorted(os.listdir(folder)):
        if not f.endswith(".json"):
            continue
        try:
            with open(os.path.join(folder, f)) as fh:
                data = json.load(fh)
        except (OSError, ValueError) as e:
            sys.exit(f"ratios.py: cannot read {f}: {e}")
        for b in data.get("benchmarks", []):
            if b.get("run_type") == "aggregate":
                continue
            out[b["name"]] = b
    return out


def rate(b, keys=("rs_per_s", "real_per_s", "values_per_s")):
    for k in keys:
        if k in b:
            return float(b[k])
    return 1.0 / float(b["real_time"])


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        print(__doc__)
        sys.exit(2)
    r = rows(sys.argv[1])
    print("\n== ratios measured in this run")
    print(f"{'benchmark':46s} {'ratio':>8s}  note")
    for name, b in r.items():
        if "<double" not in name:
            continue
        other = name.replace("<double", "<ttb::Batch")
        if other in r:
            lanes = float(r[other].get("lanes", 0)) or float("nan")
            x = rate(r[other]) / rate(b)
            goal = "  (goal >= %.1f)" % (0.75 * lanes) if name.startswith("BM_Passage") else ""
            print(f"{name.replace('<double', '<Batch/double'):46s} {x:8.2f}  x of {lanes:.0f} lanes{goal}")
    study = {}
    for name, b in r.items():
        m = re.match(r"BM_Study/lanes:(\d+)/threads:(\d+)", name)
        if m:
            study[(int(m.group(1)), int(m.group(2)))] = rate(b, ("real_per_s",))
    if study:
        w = max(k[0] for k in study)
        for lanes in sorted({k[0] for k in study}):
            if (lanes, 1) in study and (lanes, 2) in study:
                print(f"{'BM_Study lanes %d: threads 2 / 1' % lanes:46s} "
                      f"{study[(lanes, 2)] / study[(lanes, 1)]:8.2f}  (goal >= 1.9)")
        for th in (1, 2):
            if (w, th) in study and (1, th) in study and w > 1:
                print(f"{'BM_Study threads %d: lanes %d / 1' % (th, w):46s} "
                      f"{study[(w, th)] / study[(1, th)]:8.2f}  (goal >= {0.75 * w:.1f})")
        if (w, 2) in study:
            print(f"{'BM_Study best: realisations/s':46s} {study[(w, 2)]:8.2f}  (wall time)")
    for v in ("double", "ttb::Batch"):
        for rails in (1, 2):
            a = r.get(f"BM_PassageStep<{v}>/fused:1/rails:{rails}")
            b = r.get(f"BM_PassageStep<{v}>/fused:0/rails:{rails}")
            if a and b:
                print(f"{'BM_PassageStep<' + v + '> rails %d: fused / separate' % rails:46s} "
                      f"{rate(a) / rate(b):8.2f}")
    for v in ("double", "ttb::Batch"):
        a, b = r.get(f"BM_CoupledStep<{v}>/80"), r.get(f"BM_CoupledStep<{v}>/0")
        if a and b:
            print(f"{'BM_CoupledStep<' + v + '> window / whole':46s} {rate(a) / rate(b):8.2f}")


if __name__ == "__main__":
    main()
