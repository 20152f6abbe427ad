#!/usr/bin/env python3
"""The width rule, checked after the rerun: the widened cases at two periods against three.

    scripts/width_check_two_periods.py [--check]

quick's width rule (experiments/README.md, "The width rule") gives the 12.5, 14 and 16 mm cases
two baffle periods. Before the rule, the width check (reports/reference/width-check.txt) ran the
15 baffle cases of those sizes at quick with the paper's three periods. This compares them with
the committed reference's runs of the same cases (reports/reference/cases.csv, two periods):
per size and metric, the mean log-ratio three / two periods over the five slopes, and its z
against the noise model (experiments/noise/noise_model.json): sigma_c of one baffle run of case c
as the report reads it (MetricNoise::sigma_for, reports/noise.cpp: the size and slope trend where
the model keeps it, else the pooled sigma); a difference of two runs has sqrt 2 sigma_c, so the
mean of n differences has sqrt 2 sqrt(sum sigma_c^2) / n. The script checks its sigma against
the s(7,25) and s(16,45) columns noise_model.txt prints from the C++, so the two cannot drift.
Both sides are packing seed 1 of different scenes and engine builds, so each difference is one of
two independent realisations, as the z assumes.

It prints the table; with --check it exits 1 when reports/reference/width-check-two-periods.txt
is not what it prints now (a test runs that).
"""
import argparse
import csv
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "reports", "reference")
OUT = os.path.join(REF, "width-check-two-periods.txt")
METRICS = ["F_R1_peak", "F_R2_peak", "runup_R1_max", "runup_R2_max"]
SIZES = ["12.5", "14", "16"]
SLOPES = [25, 30, 35, 40, 45]


def three_periods():
    """(case, metric) -> the W3 value of width-check.txt."""
    out = {}
    with open(os.path.join(REF, "width-check.txt")) as f:
        for line in f:
            fields = line.split()
            if not fields or line.startswith("#") or fields[0] == "case":
                continue
            out[(fields[0], fields[1])] = float(fields[3])
    return out


def two_periods():
    """(case, metric) -> the committed reference's value, and case -> its periods."""
    values, periods = {}, {}
    with open(os.path.join(REF, "cases.csv")) as f:
        for row in csv.DictReader(f):
            periods[row["case"]] = row.get("periods", "")
            for m in METRICS:
                if row.get(m):
                    values[(row["case"], m)] = float(row[m])
    return values, periods


def baffle_noise(model, metric):
    for m in model["metrics"]:
        if m["metric"] == metric and m["variant"] == "baffle":
            return m
    raise SystemExit("no baffle sigma of %s in the noise model" % metric)


def trend_sigma(t, delta_m, slope_deg):
    """TrendFit::sigma_at: ln sigma^2 = a + b (ln delta - mean) + c (slope - mean)."""
    return math.sqrt(math.exp(t["a"] + t["b_log_delta"] * (math.log(delta_m) - t["mean_log_delta"])
                              + t["c_slope_per_deg"] * (slope_deg - t["mean_slope_deg"])))


def sigma_for(m, delta_m, slope_deg):
    """MetricNoise::sigma_for: the trend where the model keeps it, else the pooled sigma."""
    t = m.get("trend") or {}
    return trend_sigma(t, delta_m, slope_deg) if t.get("kept") else m["pooled"]["sigma"]


def check_against_model_text(model):
    """noise_model.txt prints the trend's sigma at (7 mm, 25 deg) and (16 mm, 45 deg), kept or
    not, from the C++ to 0.01 %: trend_sigma must give the same to that rounding."""
    with open(os.path.join(ROOT, "experiments", "noise", "noise_model.txt")) as f:
        for line in f:
            fields = line.split()
            if len(fields) < 14 or fields[0] != "baffle" or fields[1] not in METRICS:
                continue
            t = baffle_noise(model, fields[1])["trend"]
            for corner, (d, a) in zip(fields[-2:], [(0.007, 25), (0.016, 45)]):
                mine = 100 * trend_sigma(t, d, a)
                if abs(mine - float(corner.rstrip("%"))) > 0.005 + 1e-9:
                    raise SystemExit("the trend of %s at %g m, %g deg is %.4f %% here, %s in "
                                     "noise_model.txt" % (fields[1], d, a, mine, corner))


def table():
    w3 = three_periods()
    w2, periods = two_periods()
    with open(os.path.join(ROOT, "experiments", "noise", "noise_model.json")) as f:
        model = json.load(f)
    check_against_model_text(model)
    lines = [
        "# Width check after the rerun: the 12.5, 14 and 16 mm baffle cases at two periods (the",
        "# committed reference, reports/reference/cases.csv) against three (width-check.txt's W3).",
        "# made with: scripts/width_check_two_periods.py (its docstring has the statistics)",
        "# mean: exp(mean over the five slopes of ln(W3 / W2)) - 1; z: that mean log-ratio over",
        "# sqrt 2 sqrt(sum sigma_c^2) / 5, sigma_c the noise model's sigma of one baffle run of",
        "# case c (its size and slope trend where kept); sigma: the rms of the five sigma_c.",
        "#",
        "%-14s %6s %3s %8s %12s %8s %7s" % ("metric", "size", "n", "periods", "mean W3/W2", "sigma", "z"),
    ]
    for metric in METRICS:
        m = baffle_noise(model, metric)
        for size in SIZES:
            cases = ["mono-d%s-a%d-baffle" % (size, a) for a in SLOPES]
            ratios = [math.log(w3[(c, metric)] / w2[(c, metric)]) for c in cases]
            var = [sigma_for(m, float(size) / 1000, a) ** 2 for a in SLOPES]
            n = len(ratios)
            mean = sum(ratios) / n
            z = mean / (math.sqrt(2) * math.sqrt(sum(var)) / n)
            p = sorted({periods[c] for c in cases})
            lines.append(
                "%-14s %4s mm %3d %8s %+10.1f %% %6.1f %% %+7.2f"
                % (metric, size, n, "/".join(p), 100 * (math.exp(mean) - 1),
                   100 * math.sqrt(sum(var) / n), z)
            )
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed file")
    args = ap.parse_args()
    text = table()
    if not args.check:
        sys.stdout.write(text)
        return 0
    try:
        with open(OUT) as f:
            have = f.read()
    except OSError:
        have = ""
    if have != text:
        sys.stderr.write("%s is stale; now:\n%s" % (os.path.relpath(OUT, ROOT), text))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
