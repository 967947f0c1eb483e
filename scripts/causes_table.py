#!/usr/bin/env python3
"""Reads the runs of scripts/causes.sh (out/causes/NAME/rate-R/{history.csv,summary.json})
and prints one line per run: the strength from the peak of the mean boundary force
(what rocksph reports), from the peak of the top and of the bottom force, the top/bottom
balance at the mean's peak, damaged/failed at the peak, the force at the first failed
particle as a fraction of the peak, and the DIF of each definition over 1 /s.

Usage: scripts/causes_table.py [--md] NAME[@REF] ...   (names under out/causes/)
The DIFs are over NAME's lowest rate, or over REF's lowest rate when NAME@REF is given
(for variants run at 120 /s only, e.g. the ramp, whose 1 /s run is the baseline's).
"""
import csv, json, math, os, sys

ROOT = "out/causes"


def load(run):
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    rows = []
    with open(os.path.join(run, "history.csv")) as f:
        lines = [l for l in f if not l.startswith("#")]
    for r in csv.DictReader(lines):
        rows.append({k: float(v) for k, v in r.items()})
    return s, rows


def strength_of(s, rows):
    """Scale from a boundary force (N per m thickness) to the reported strength, Pa."""
    case = json.load(open(s["_case"]))
    if case["geometry"]["shape"] == "disc":
        d = case["geometry"]["diameter"]
        return lambda f: 2.0 * f / (math.pi * d * case["thickness"]), "disc"
    w = case["geometry"]["size"][0]
    return lambda f: f / (w * case["thickness"]), "box"


def analyse(run):
    s, rows = load(run)
    s["_case"] = os.path.join(run, "case.json")
    conv, shape = strength_of(s, rows)
    mean = [0.5 * (r["force_top"] + r["force_bottom"]) for r in rows]
    ip = max(range(len(rows)), key=lambda i: mean[i])
    it = max(range(len(rows)), key=lambda i: rows[i]["force_top"])
    ib = max(range(len(rows)), key=lambda i: rows[i]["force_bottom"])
    pk = rows[ip]
    # Disc centre: tensile strain rate (1 + 3 nu) d(sigma_t)/dt / E (plane stress, Hondros
    # sigma_yy = -3 sigma_xx; granite E = 75.2 GPa, nu = 0.2), from the slope of the mean
    # force between 20 % and 60 % of its peak.
    i20 = next(i for i in range(ip + 1) if mean[i] >= 0.2 * mean[ip])
    i60 = next(i for i in range(ip + 1) if mean[i] >= 0.6 * mean[ip])
    rate = (conv(mean[i60]) - conv(mean[i20])) / (rows[i60]["time"] - rows[i20]["time"]) \
        if i60 > i20 else float("nan")
    centre_rate = 1.6 * rate / 75.2e9 if shape == "disc" else float("nan")
    first = next((i for i, r in enumerate(rows) if r["failed"] > 0), None)
    firstd = next((i for i, r in enumerate(rows) if r["damaged"] > 0), None)
    return {
        "sigma": conv(mean[ip]) / 1e6,
        "sigma_top": conv(rows[it]["force_top"]) / 1e6,
        "sigma_bottom": conv(rows[ib]["force_bottom"]) / 1e6,
        "balance": pk["force_top"] / pk["force_bottom"] if pk["force_bottom"] else float("nan"),
        "t_peak": pk["time"],
        "strain_peak": pk["strain"],
        "damaged": int(pk["damaged"]),
        "failed": int(pk["failed"]),
        "first_failed_frac": mean[first] / mean[ip] if first is not None and first <= ip else float("nan"),
        "first_damaged_frac": mean[firstd] / mean[ip] if firstd is not None and firstd <= ip else float("nan"),
        "centre_rate": centre_rate,
        "steps": s["steps"],
        "wall": s["wall_seconds"],
        "stop": s["stop_reason"],
        "backend": s["backend"],
        "shape": shape,
    }


def runs(name):
    """(rate, analysis) of every finished rate of out/causes/NAME, lowest first."""
    base = os.path.join(ROOT, name)
    if not os.path.isdir(base):
        return []
    rates = sorted((float(d[5:]), d) for d in os.listdir(base) if d.startswith("rate-")
                   and os.path.exists(os.path.join(base, d, "summary.json")))
    return [(r, analyse(os.path.join(base, d))) for r, d in rates]


def markdown(args):
    """One Markdown row per NAME[@REF]: strength at the reference rate and at 120 /s,
    DIF of the mean, bottom and top force, damaged/failed at the peak, F(first failed)/F(peak)
    and wall times."""
    print("| run | σ at 1 /s (MPa) | σ at 120 /s (MPa) | DIF mean (bottom, top) | damaged/failed at peak, 1 / 120 /s "
          "| F(first failure)/F(peak), 1 / 120 /s | top/bottom at peak, 120 /s | wall 1 + 120 /s (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for arg in args:
        name, _, refname = arg.partition("@")
        res = dict(runs(name))
        ref = dict(runs(refname)) if refname else res
        lo, hi = ref.get(1.0), res.get(120.0)
        if lo is None or hi is None:
            continue
        own = "" if 1.0 in res and not refname else " (baseline's)"
        print(f"| {name} | {lo['sigma']:.2f}{own} | {hi['sigma']:.2f} | {hi['sigma'] / lo['sigma']:.2f} "
              f"({hi['sigma_bottom'] / lo['sigma_bottom']:.2f}, {hi['sigma_top'] / lo['sigma_top']:.2f}) "
              f"| {lo['damaged']}/{lo['failed']} / {hi['damaged']}/{hi['failed']} "
              f"| {lo['first_failed_frac']:.2f} / {hi['first_failed_frac']:.2f} | {hi['balance']:.2f} "
              f"| {lo['wall']:.0f} + {hi['wall']:.0f} |")


def main():
    if sys.argv[1:2] == ["--md"]:
        markdown(sys.argv[2:])
        return
    hdr = ("name", "rate", "sigma(mean)", "DIF", "sigma(top)", "DIF", "sigma(bot)", "DIF",
           "top/bot@pk", "t_peak", "strain@pk", "dmg/fail@pk", "F1fail/Fpk", "F1dmg/Fpk", "centre_rate",
           "steps", "wall", "stop")
    print("\t".join(hdr))
    for arg in sys.argv[1:]:
        name, _, refname = arg.partition("@")
        res = runs(name)
        if not res:
            continue
        ref = runs(refname)[0][1] if refname else res[0][1]
        for r, a in res:
            print("\t".join(str(x) for x in (
                name, f"{r:g}",
                f"{a['sigma']:.2f}", f"{a['sigma'] / ref['sigma']:.3f}",
                f"{a['sigma_top']:.2f}", f"{a['sigma_top'] / ref['sigma_top']:.3f}",
                f"{a['sigma_bottom']:.2f}", f"{a['sigma_bottom'] / ref['sigma_bottom']:.3f}",
                f"{a['balance']:.3f}", f"{a['t_peak']:.3e}", f"{a['strain_peak']:.3e}",
                f"{a['damaged']}/{a['failed']}", f"{a['first_failed_frac']:.2f}",
                f"{a['first_damaged_frac']:.2f}", f"{a['centre_rate']:.3g}", a["steps"], f"{a['wall']:.0f}",
                a["stop"])))


if __name__ == "__main__":
    main()
