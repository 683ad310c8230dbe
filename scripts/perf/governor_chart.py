#!/usr/bin/python3
"""Plots the quality governor's trace (tests/governor/governor_test.cpp with HOLO_GOVERNOR_TRACE):
frame time (smoothed and last frame) against the budget, and the level chosen, over time; the hog's
phase shaded. Usage: governor_chart.py TRACE.csv OUT.png (Debian's python3-matplotlib)."""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(trace, out):
    rows, notes = [], []
    with open(trace) as f:
        for line in f:
            if line.startswith("#"):
                notes.append(line[1:].strip())
    with open(trace) as f:
        for r in csv.DictReader(l for l in f if not l.startswith("#")):
            if not r["phase"].startswith("calibrate"):  # at a budget of 10 s: not the governed run
                rows.append(r)
    t = [float(r["t_s"]) for r in rows]
    t0 = t[0]
    t = [x - t0 for x in t]
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(9, 6), gridspec_kw={"height_ratios": [3, 2]})
    a.plot(t, [float(r["last_ms"]) for r in rows], ".", ms=3, color="0.6", label="last frame")
    a.plot(t, [float(r["smoothed_ms"]) for r in rows], "-", color="C0", label="smoothed (governor's filter)")
    a.plot(t, [float(r["budget_ms"]) for r in rows], "--", color="C3", label="budget")
    a.plot(t, [1.1 * float(r["budget_ms"]) for r in rows], ":", color="C3", label="budget + 10 %")
    b.step(t, [int(r["level"]) for r in rows], where="post", color="C2")
    top = int(rows[0]["top"])
    b.set_yticks(range(top + 1))
    b.set_ylim(-0.3, top + 0.3)
    for ax in (a, b):
        for k, phase in enumerate(("hog", "hog_2")):
            hog = [x for x, r in zip(t, rows) if r["phase"] == phase]
            if hog:
                ax.axvspan(min(hog), max(hog), color="C1", alpha=0.15,
                           label="CPU hog on core 0" if ax is a and k == 0 else None)
    budget = float(rows[-1]["budget_ms"])
    a.set_ylim(0, 2.5 * budget)  # the first frames after a start or a change take longer (psi_r)
    a.set_ylabel("tracer frame time (ms)")
    a.legend(loc="upper left", fontsize=8)
    b.set_ylabel("level (0 = cheapest)")
    b.set_xlabel("time (s)")
    a.set_title("reflection_tracer quality governor under a CPU hog")
    if notes:
        fig.text(0.01, 0.005, "; ".join(notes), fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
