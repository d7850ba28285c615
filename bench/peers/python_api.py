#!/usr/bin/env python3
"""clshade-bench's Python API row: the bench scene shaded through the clshade Python package.

clshade-bench runs this once per round with a directory that holds the scene in clshade's JSON
format (scene.json) and the samples as (N, 3) interleaved float32 arrays (positions.f32,
normals.f32, raw little-endian), the same arrays its "clshade precise interleaved (C++)" row
gives Shader::shade, and reads the JSON this prints on stdout. Standalone:

    python3 python_api.py --data DIR --warmup 2 --repetitions 3 [--device D]

Each timed evaluation is one `ctx.shade(scene, positions, normals)` call as a user writes it:
the package checks the arrays, hands them to the library without a copy, and returns a new
(N, 3) float32 array. Its end-to-end time is the wall time of that call. The warm-up calls load
(or build) the program; the C++ row uses the same options.
"""

import argparse
import json
import os
import platform
import sys
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, help="directory with scene.json and the arrays")
    p.add_argument("--warmup", type=int, default=2, help="untimed calls first")
    p.add_argument("--repetitions", type=int, default=3, help="timed calls")
    p.add_argument("--device", default=None, help="device selector (default: clshade's)")
    p.add_argument("--output", help="write the last call's rgb here (float32, 3 per sample)")
    return p.parse_args()


def main():
    args = parse_args()
    import numpy as np

    import clshade

    scene = clshade.Scene.load(os.path.join(args.data, "scene.json"))
    arrays = {}
    for name in ("positions", "normals"):
        a = np.fromfile(os.path.join(args.data, name + ".f32"), dtype="<f4")
        if a.size % 3:
            raise SystemExit(f"python_api.py: {name}.f32 holds {a.size} floats, not N x 3")
        arrays[name] = a.reshape(-1, 3)
    if arrays["positions"].shape != arrays["normals"].shape:
        raise SystemExit("python_api.py: positions.f32 and normals.f32 differ in size")

    ctx = clshade.Context(args.device)
    # The C++ row's options: the specialised kernel, built (or loaded) before the timed calls.
    options = {"precision": "precise", "specialise": "always"}
    results = {
        "clshade_version": clshade.__version__,
        "numpy_version": np.__version__,
        "python_version": platform.python_version(),
        "device": ctx.device["name"],
        "warmup_seconds": [],
        "end_to_end_seconds": [],
        "total_seconds": [],
        "kernel_seconds": [],
        "converted_inputs": [],
    }
    rgb = None
    for i in range(args.warmup + args.repetitions):
        rgb = None  # the previous output is released before the call, as in a loop of frames
        t0 = time.perf_counter()
        rgb = ctx.shade(scene, arrays["positions"], arrays["normals"], **options)
        seconds = time.perf_counter() - t0
        stats = ctx.last_stats
        if i < args.warmup:
            results["warmup_seconds"].append(seconds)
            continue
        results["end_to_end_seconds"].append(seconds)
        results["total_seconds"].append(stats["total_seconds"])
        results["kernel_seconds"].append(stats["kernel_seconds"])
        results["converted_inputs"] += [n for n in stats["converted_inputs"]
                                        if n not in results["converted_inputs"]]
    if args.output and rgb is not None:
        rgb.tofile(args.output)
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
