#!/usr/bin/python3
"""Charts of docs/results/ from the CSV files holo-eval writes (Debian's python3-matplotlib).

    /usr/bin/python3 scripts/eval/plot_results.py --in docs/results --out docs/results

Reads whichever of these exist in --in and writes one PNG per chart to --out:
  speed_accuracy.csv  exhibit,object,method,knob,value,frame_ms,mse,on_front
      -> speed_accuracy_<exhibit>.png: frame time (log x) vs fg-region MSE (log y), one marker
         per method, the Pareto front (on_front = 1, computed by holo-eval) drawn as a step line.
  step_scaling.csv    exhibit,method,step,fg_points,view_pixels,ms[,knob]
      -> step_time_vs_points.png, step_time_vs_pixels.png (ours step by step, the others' totals)
  stability.csv       scenario,method,frame,error,event_frame[,region_error]
      -> stability_<scenario>.png: error over time per method (whole object; dashed: the
         dynamic region when the CSV has it), the event marked.
  budget.csv          exhibit,object,step,swapped,mse,region_px,drop,share
      -> budget.png: the error budget, one row per exhibit/object and one column per stage swapped
         for ground truth (cumulative, in pipeline order): each cell the share of ours' error
         above the noise floor that the stage removes (red: removes, blue: adds), annotated in %;
         the last column what remains with every stage swapped over the floor.
Prints one line per chart ("wrote <file>: <n> points ...") and exits 1 on a malformed CSV,
naming the file, the line and the column.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display on CI
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = {"ours": "o", "ibl": "s", "ssrt": "^", "mcpt": "D", "pt": "x"}
COLORS = {"ours": "tab:red", "ibl": "tab:blue", "ssrt": "tab:green", "mcpt": "tab:purple",
          "pt": "tab:gray"}
LABELS = {"pt": "pt (ground-truth path tracer on the true scene, spp sweep: reference)", "mcpt": "mcpt (tracer node, on the cloud)"}


class CsvError(Exception):
    pass


def read_csv(path, columns, numeric):
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise CsvError(f"{path}:1: missing column(s) {', '.join(missing)} "
                           f"(found: {', '.join(reader.fieldnames or [])})")
        for row in reader:
            for c in numeric:
                try:
                    row[c] = float(row[c]) if row[c] not in ("", "n/a", "nan") else math.nan
                except ValueError:
                    raise CsvError(f"{path}:{reader.line_num}: column {c}: not a number: {row[c]!r}")
            rows.append(row)
    return rows


def finite(*xs):
    return all(isinstance(x, float) and math.isfinite(x) and x > 0 for x in xs)


def plot_speed_accuracy(rows, out_dir):
    written = []
    for exhibit in sorted({r["exhibit"] for r in rows}):
        ex = [r for r in rows if r["exhibit"] == exhibit and finite(r["frame_ms"], r["mse"])]
        fig, ax = plt.subplots(figsize=(7, 5))
        for method in sorted({r["method"] for r in ex}):
            pts = sorted((r for r in ex if r["method"] == method), key=lambda r: r["frame_ms"])
            ax.plot([r["frame_ms"] for r in pts], [r["mse"] for r in pts],
                    marker=MARKERS.get(method, "x"), color=COLORS.get(method), linestyle=":",
                    label=LABELS.get(method, method))
            for r in pts:
                ax.annotate(f'{r["knob"]}={r["value"]}', (r["frame_ms"], r["mse"]),
                            fontsize=6, xytext=(3, 3), textcoords="offset points")
        front = sorted((r for r in ex if r["on_front"] == 1.0), key=lambda r: r["frame_ms"])
        if front:
            xs, ys = [], []
            for r in front:  # step line: the best error reachable at each frame time
                if xs:
                    xs.append(r["frame_ms"]); ys.append(ys[-1])
                xs.append(r["frame_ms"]); ys.append(r["mse"])
            ax.plot(xs, ys, color="black", linewidth=1.5, alpha=0.6, label="Pareto front (methods on the cameras' input)")
            ax.scatter([r["frame_ms"] for r in front], [r["mse"] for r in front], s=90,
                       facecolors="none", edgecolors="black", zorder=5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("frame time of the reflection step (ms, log)")
        ax.set_ylabel("MSE in the dynamic foreground reflection region (log)")
        ax.set_title(f"Speed vs accuracy: {exhibit}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        name = f"speed_accuracy_{exhibit}.png"
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, name), dpi=110)
        plt.close(fig)
        written.append(f"wrote {name}: {len(ex)} points, {len(front)} on the Pareto front")
    return written


def plot_step_scaling(rows, out_dir):
    """Per-step time against foreground points and against view pixels. Ours is drawn step by
    step (the tracer node's own steps); other methods only as their total when they have one.
    The points chart leaves out the view_size sweep (its pixel count differs); the pixels chart
    shows the median over the runs at each pixel count."""
    written = []
    totals = {r["method"] for r in rows if r["step"] == "total"}
    shown = [r for r in rows if r["method"] == "ours" or r["method"] not in totals or r["step"] == "total"]
    for xcol, name, label in (("fg_points", "step_time_vs_points.png", "foreground points per frame"),
                              ("view_pixels", "step_time_vs_pixels.png", "view pixels (4 views)")):
        fig, ax = plt.subplots(figsize=(7, 5))
        n = 0
        for key in sorted({(r["method"], r["step"]) for r in shown}):
            pts = [r for r in shown if (r["method"], r["step"]) == key and finite(r[xcol], r["ms"])]
            if xcol == "fg_points":
                pts = [r for r in pts if r.get("knob", "base") != "view_size"]
                xy = sorted((r[xcol], r["ms"]) for r in pts)
            else:
                by = {}
                for r in pts:
                    by.setdefault(r[xcol], []).append(r["ms"])
                xy = sorted((x, sorted(v)[len(v) // 2]) for x, v in by.items())
            if not xy:
                continue
            n += len(xy)
            style = "-" if key[1] == "total" else ":"
            ax.plot([x for x, _ in xy], [y for _, y in xy], marker=MARKERS.get(key[0], "."),
                    linestyle=style, color=COLORS.get(key[0]) if key[1] == "total" else None,
                    label=f"{key[0]}: {key[1]}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("step time (ms per frame)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, name), dpi=110)
        plt.close(fig)
        written.append(f"wrote {name}: {n} points")
    return written


def plot_stability(rows, out_dir):
    written = []
    for scenario in sorted({r["scenario"] for r in rows}):
        sc = [r for r in rows if r["scenario"] == scenario]
        fig, ax = plt.subplots(figsize=(7, 4))
        n = 0
        for method in sorted({r["method"] for r in sc}):
            pts = sorted((r for r in sc if r["method"] == method), key=lambda r: r["frame"])
            ax.plot([r["frame"] for r in pts], [r["error"] for r in pts], label=f"{method}, whole object",
                    color=COLORS.get(method))
            region = [r for r in pts if isinstance(r.get("region_error"), float) and math.isfinite(r["region_error"])]
            if region:  # the dynamic region's error (what `metric: region` checks compare)
                ax.plot([r["frame"] for r in region], [r["region_error"] for r in region],
                        label=f"{method}, dynamic region", color=COLORS.get(method), linestyle="--")
            n += len(pts)
        events = sorted({r["event_frame"] for r in sc if math.isfinite(r["event_frame"])})
        for e in events:
            ax.axvline(e, color="gray", linestyle="--", linewidth=1)
        ax.set_xlabel("frame")
        ax.set_ylabel("error")
        ax.set_title(f"Stability: {scenario}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        name = f"stability_{scenario}.png"
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, name), dpi=110)
        plt.close(fig)
        written.append(f"wrote {name}: {n} points, {len(events)} event(s)")
    return written


def plot_budget(rows, out_dir):
    cases = []
    for r in rows:
        c = (r["exhibit"], r["object"])
        if c not in cases:
            cases.append(c)
    stages = [r["step"] for r in rows if (r["exhibit"], r["object"]) == cases[0]
              and r["step"] not in ("ours", "noise floor")]
    grid, notes = [], []
    for c in cases:
        by = {r["step"]: r for r in rows if (r["exhibit"], r["object"]) == c}
        ours, floor = by.get("ours", {}).get("mse", math.nan), by.get("noise floor", {}).get("mse", math.nan)
        last = by.get(stages[-1], {}).get("mse", math.nan) if stages else math.nan
        rest = (last - floor) / (ours - floor) if finite(ours) and math.isfinite(floor) and ours > floor else math.nan
        grid.append([by.get(s, {}).get("share", math.nan) for s in stages] + [rest])
        notes.append(f"{c[0]}/{c[1]}  (ours {ours * 100:.2f}, floor {floor * 100:.2f})")
    cols = stages + ["rest"]
    fig, ax = plt.subplots(figsize=(1.3 * len(cols) + 4, 0.45 * len(cases) + 1.8))
    vals = [[v if math.isfinite(v) else 0.0 for v in row] for row in grid]
    im = ax.imshow(vals, cmap="coolwarm", vmin=-1.0, vmax=1.0, aspect="auto")
    for i, row in enumerate(grid):
        for j, v in enumerate(row):
            ax.text(j, i, f"{v * 100:.0f} %" if math.isfinite(v) else "n/a", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels(cols, fontsize=8)
    ax.set_yticks(range(len(cases)))
    ax.set_yticklabels(notes, fontsize=8)
    ax.set_title("Error budget of ours: share of (ours - noise floor) each swapped stage removes\n"
                 "(region MSE x 10^-2 in the labels; stages swapped cumulatively, left to right)", fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.03)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "budget.png"), dpi=110)
    plt.close(fig)
    return [f"wrote budget.png: {len(cases)} cases, {len(stages)} stages"]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--in", dest="inp", required=True, help="folder holding the CSV files")
    ap.add_argument("--out", required=True, help="folder for the PNG files")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    lines = []
    try:
        p = os.path.join(args.inp, "speed_accuracy.csv")
        if os.path.exists(p):
            lines += plot_speed_accuracy(read_csv(
                p, ["exhibit", "object", "method", "knob", "value", "frame_ms", "mse", "on_front"],
                ["frame_ms", "mse", "on_front"]), args.out)
        p = os.path.join(args.inp, "step_scaling.csv")
        if os.path.exists(p):
            lines += plot_step_scaling(read_csv(
                p, ["exhibit", "method", "step", "fg_points", "view_pixels", "ms"],
                ["fg_points", "view_pixels", "ms"]), args.out)
        p = os.path.join(args.inp, "stability.csv")
        if os.path.exists(p):
            with open(p, newline="") as f:  # region_error: optional (older CSVs lack it)
                has_region = "region_error" in (csv.DictReader(f).fieldnames or [])
            lines += plot_stability(read_csv(
                p, ["scenario", "method", "frame", "error", "event_frame"],
                ["frame", "error", "event_frame"] + (["region_error"] if has_region else [])), args.out)
        p = os.path.join(args.inp, "budget.csv")
        if os.path.exists(p):
            lines += plot_budget(read_csv(
                p, ["exhibit", "object", "step", "swapped", "mse", "region_px", "drop", "share"],
                ["mse", "region_px", "drop", "share"]), args.out)
    except CsvError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if not lines:
        print(f"error: {args.inp}: none of speed_accuracy.csv, step_scaling.csv, stability.csv, budget.csv",
              file=sys.stderr)
        return 1
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
