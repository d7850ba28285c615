#!/usr/bin/env python3
"""Speed against error from clshade-bench --json output.

Usage: python3 bench/plot.py result.json out.png [--x max_rel_err|p999_abs_err]
                             [--markdown table.md]

One labelled point per clshade mode and peer, log-log: x is the error against the double
reference, y the sample-lights per second. The roofline bound for float32 samples and the
throughput targets are drawn as horizontal lines. --markdown also writes the results and the
targets as Markdown tables, for docs/PERFORMANCE.md.
"""
import argparse
import json
import os
import sys

DEBIAN_PYTHON = "/usr/bin/python3"

try:
    import matplotlib
except ImportError:
    # Debian's python3-matplotlib belongs to the system interpreter; a pyenv or venv python3
    # earlier on PATH does not see it.
    if os.path.exists(DEBIAN_PYTHON) and os.path.realpath(sys.executable) != os.path.realpath(
            DEBIAN_PYTHON):
        os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON] + sys.argv)
    sys.exit("plot.py needs matplotlib: apt-get install python3-matplotlib")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# An exact result (the reference itself) has no logarithm; it is drawn at this floor.
ERROR_FLOOR = 1e-16


def float32_bound(doc):
    """The roofline bound in sample-lights/s for float32 inputs and outputs (36 B/sample)."""
    roof = doc.get("roofline") or {}
    lights = doc.get("light_count") or 0
    if not lights:
        return None
    flops = doc["flops_per_sample_light"] + doc["flops_per_sample"] / lights
    bytes_per_sl = 36.0 / lights
    seconds = 0.0
    if roof.get("fp32_gflops_per_s"):
        seconds = max(seconds, flops / (roof["fp32_gflops_per_s"] * 1e9))
    if roof.get("stream_gbytes_per_s"):
        seconds = max(seconds, bytes_per_sl / (roof["stream_gbytes_per_s"] * 1e9))
    return 1.0 / seconds if seconds > 0 else None


def style(row):
    if row["kind"] == "peer":
        return dict(marker="s", color="tab:gray", fillstyle="full")
    colours = {"reference": "tab:purple", "precise": "tab:blue", "fast": "tab:red",
               "precise+half": "tab:cyan", "fast+half": "tab:orange"}
    colour = colours.get(row["precision"], "tab:green")
    other_shape = row["name"].endswith("-shape")
    return dict(marker="o", color=colour, fillstyle="none" if other_shape else "full")


def place_labels(fig, ax, points):
    """Labels beside their points, moved up or down where they would cover one another."""
    fig.canvas.draw()  # fixes the axis limits, so data map to pixels
    placed = []  # (x0, y0, x1, y1) in pixels
    char_w, line_h = 5.0, 9.0  # fontsize 7 at 110 dpi, roughly
    for x, y, label in sorted(points, key=lambda p: -p[1]):
        px, py = ax.transData.transform((x, y))
        w = char_w * len(label)
        for dy in (4, -11, 13, -20, 22, -29, 31, -38):
            box = (px + 6, py + dy, px + 6 + w, py + dy + line_h)
            if all(box[2] < b[0] or box[0] > b[2] or box[3] < b[1] or box[1] > b[3]
                   for b in placed):
                break
        placed.append(box)
        ax.annotate(label, (x, y), textcoords="offset points",
                    xytext=(6 * 72 / fig.dpi, dy * 72 / fig.dpi), fontsize=7)


def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def table(head, rows):
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + [
        "| " + " | ".join(r) + " |" for r in rows]


def markdown(doc):
    """Throughput, accuracy, speed-ups and targets as Markdown tables."""
    results = doc["results"]
    peers = [r["name"] for r in results if r["kind"] == "peer" and r.get("sample_lights_per_s")]
    speed, accuracy, speedup = [], [], []
    for r in results:
        if r.get("error"):
            speed.append([r["name"], r["error"]] + ["-"] * 6)
            continue
        k = r.get("kernel_seconds_median")
        kernel = "-" if k is None else (
            f"{k * 1e3:.3g} [{r['kernel_seconds_min'] * 1e3:.3g}, "
            f"{r['kernel_seconds_max'] * 1e3:.3g}]")
        e2e = r.get("end_to_end_seconds_median")
        cold, warm = r.get("build_seconds_cold"), r.get("build_seconds_warm")
        rate = r.get("sample_lights_per_s")
        speed.append([r["name"], fmt(rate and rate * 1e-9, ".3f"),
                      fmt(r.get("gbytes_per_s"), ".2f"), fmt(r.get("gflops_per_s"), ".1f"),
                      fmt(r.get("percent_of_roofline"), ".1f"), kernel,
                      fmt(e2e and e2e * 1e3, ".3g"),
                      "-" if cold is None else f"{cold:.2f} / {fmt(warm, '.2f')}"])
        if r.get("max_abs_err") is not None:
            accuracy.append([r["name"], fmt(r["max_abs_err"], ".2e"), fmt(r["max_rel_err"], ".2e"),
                             fmt(r["p999_abs_err"], ".2e"), fmt(r["max_8bit_diff"], "d"),
                             fmt(r["nonfinite"], "d"), fmt(r.get("accuracy_samples"), "d")])
        if rate and r["kind"] != "roofline":
            s = r.get("speedup_vs") or {}
            speedup.append([r["name"]] + [fmt(s.get(p), ".2f") + ("x" if p in s else "")
                                          for p in peers])
    lines = table(["name", "G sample-lights/s", "GB/s", "GFLOP/s", "% of roofline",
                   "kernel ms, median [min, max]", "end-to-end ms", "build s, cold / warm"],
                  speed)
    lines += [""] + table(["name", "max abs err", "max rel err", "p99.9 abs err",
                           "max 8-bit diff", "non-finite", "samples compared"], accuracy)
    lines += [""] + table(["speed-up over"] + peers, speedup)
    targets = []
    for t in doc.get("targets", []):
        met = "not measured" if t["met"] is None else ("yes" if t["met"] else "**no**")
        targets.append([t["description"], f"{fmt(t['value'], '.3g')} {t['unit']}", met])
    lines += [""] + table(["target", "measured", "met"], targets)
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json_file")
    ap.add_argument("png_file")
    ap.add_argument("--x", choices=["max_rel_err", "p999_abs_err"], default="max_rel_err")
    ap.add_argument("--markdown", metavar="FILE", help="also write the tables in Markdown")
    args = ap.parse_args()

    try:
        with open(args.json_file) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"plot.py: cannot read {args.json_file}: {e}")
    rows = [r for r in doc["results"]
            if r["kind"] in ("clshade", "peer") and r.get("sample_lights_per_s")
            and r.get(args.x) is not None]
    if not rows:
        sys.exit(f"{args.json_file}: no results with sample_lights_per_s and {args.x}")

    fig, ax = plt.subplots(figsize=(11, 7), dpi=110)
    points = []
    for r in rows:
        x = max(r[args.x], ERROR_FLOOR)
        y = r["sample_lights_per_s"]
        ax.plot([x], [y], linestyle="none", markersize=8, **style(r))
        points.append((x, y, r["name"] + (" (exact)" if r[args.x] <= 0 else "")))

    bound = float32_bound(doc)
    if bound:
        ax.axhline(bound, color="black", linestyle="--", linewidth=1)
        ax.annotate("roofline bound, float32 samples", (0.01, bound),
                    xycoords=("axes fraction", "data"), textcoords="offset points",
                    xytext=(0, 4), fontsize=7)
    for target, name in ((1.5e9, "precise target"), (2.5e9, "fast target")):
        ax.axhline(target, color="tab:green", linestyle=":", linewidth=1)
        ax.annotate(name, (0.99, target), xycoords=("axes fraction", "data"),
                    textcoords="offset points", xytext=(0, 4), fontsize=7, color="tab:green",
                    ha="right")

    ax.set_xscale("log")
    ax.set_yscale("log")
    # Room on the right for the labels of the least accurate points.
    ax.set_xlim(right=max(p[0] for p in points) * 300)
    place_labels(fig, ax, points)
    ax.set_xlabel({"max_rel_err": "max relative error vs double reference "
                                  "(|out - ref| / max(|ref|, 1e-3))",
                   "p999_abs_err": "99.9th percentile absolute error vs double reference"}[args.x])
    ax.set_ylabel("sample-lights per second")
    device = doc.get("device", {}).get("name", "?")
    ax.set_title(f"clshade-bench: {doc.get('samples')} samples x {doc.get('light_count')} lights "
                 f"({doc.get('light_mix')}), {device}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    fig.text(0.01, 0.005, doc.get("command_line", ""), fontsize=6, color="gray")
    fig.tight_layout()
    fig.savefig(args.png_file)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(markdown(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
