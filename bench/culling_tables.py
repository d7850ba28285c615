#!/usr/bin/env python3
"""Markdown tables from clshade-bench --culling --json output, for docs/PERFORMANCE.md.

Usage: python3 bench/culling_tables.py result.json [out.md]

The target (culled T = 0 against unculled), then one line per light set, count and threshold.
Standard library only.
"""
import json
import sys


def fmt(v, spec):
    """format(v, spec); a trailing x (a ratio) is appended after formatting."""
    if v is None:
        return "-"
    if spec.endswith("x"):
        return format(v, spec[:-1]) + "x"
    return format(v, spec)


def threshold(t):
    if t == 0:
        return "0"
    inv = 1.0 / t
    return "1/%d" % round(inv) if abs(inv - round(inv)) < 1e-9 else "%.3g" % t


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def ms(row, key):
    v = row.get(key)
    return fmt(None if v is None else v * 1e3, ".1f")


def giga(v):
    return fmt(None if v is None else v * 1e-9, ".3f")


def markdown(doc):
    rows = [r for r in doc["results"] if r.get("error") is None]
    target = [r for r in rows if r.get("part") == "target"]
    out = []
    t = doc["target"]
    head = ["lights", "image (shaded samples)", "within range of a sample: mean [min, max]",
            "lights evaluated per sample", "unculled G s-l/s (ms)", "culled T = 0 G s-l/s (ms)",
            "cull ms", "speed-up, whole calls", "speed-up, kernels",
            "speed-up over unculled on shaded samples only", "max \\|culled - unculled\\|",
            "/ precise bound"]
    lines = []
    for r in target:
        u = r["unculled"]
        lines.append([
            str(r["light_count"]), "%s (%d)" % (r["image"], t["shaded_samples"]),
            "%.1f [%d, %d]" % (t["reached_lights_per_sample"], t["reached_lights_min"],
                                t["reached_lights_max"]),
            fmt(r["mean_lights_per_sample"], ".1f"),
            "%s (%s)" % (giga(u["sample_lights_per_s"]), ms(u, "end_to_end_seconds_median")),
            "%s (%s)" % (giga(r["sample_lights_per_s"]), ms(r, "end_to_end_seconds_median")),
            ms(r, "cull_seconds_median"),
            "**%s**" % fmt(r["speedup_vs_unculled"], ".1fx"),
            fmt(r["kernel_speedup_vs_unculled"], ".1fx"),
            fmt(r.get("speedup_vs_unculled_shaded_only"), ".1fx"),
            fmt(r["max_abs_diff_vs_unculled"], ".2e"),
            fmt(r["diff_allowance_ratio"], ".3g")])
    out.append(table(head, lines))

    head = ["light set", "lights", "T", "lights evaluated per sample (share)",
            "speed-up, whole calls", "speed-up, kernels", "cull ms / total ms",
            "reported bound", "max \\|culled - unculled\\|, R / G / B",
            "/ (T + precise bound)"]
    lines = []
    for r in rows:
        if r.get("part") != "table":
            continue
        rgb = r["max_abs_diff_vs_unculled_rgb"]
        lines.append([
            r["light_set"], str(r["light_count"]), threshold(r["cull_threshold"]),
            "%.1f (%.1f%%)" % (r["mean_lights_per_sample"],
                               100.0 * r["mean_lights_per_sample"] / r["light_count"]),
            fmt(r["speedup_vs_unculled"], ".2fx"), fmt(r["kernel_speedup_vs_unculled"], ".2fx"),
            "%s / %s" % (ms(r, "cull_seconds_median"), ms(r, "end_to_end_seconds_median")),
            fmt(r["cull_bound"], ".2e"), " / ".join(fmt(v, ".1e") for v in rgb),
            fmt(r["diff_allowance_ratio"], ".3f")])
    out.append(table(head, lines))

    head = ["light set", "lights", "unculled ms, whole call (kernel)", "unculled G s-l/s",
            "mean unculled value"]
    lines, seen = [], set()
    for r in rows:
        key = (r.get("part"), r["light_set"], r["light_count"])
        if r.get("part") != "table" or key in seen:
            continue
        seen.add(key)
        u = r["unculled"]
        lines.append([r["light_set"], str(r["light_count"]),
                      "%s (%s)" % (ms(u, "end_to_end_seconds_median"),
                                   ms(u, "kernel_seconds_median")),
                      giga(u["sample_lights_per_s"]), fmt(r["mean_unculled_value"], ".3f")])
    out.append(table(head, lines))

    head = ["target", "measured", "met"]
    lines = []
    for tg in doc["targets"]:
        met = "not measured" if tg["met"] is None else ("yes" if tg["met"] else "**no**")
        description = tg["description"].replace("|", "\\|")
        lines.append([description, "%s %s" % (fmt(tg["value"], ".3g"), tg["unit"]), met])
    out.append(table(head, lines))
    return "\n".join(out)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        doc = json.load(f)
    text = markdown(doc)
    if len(sys.argv) == 3:
        with open(sys.argv[2], "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
