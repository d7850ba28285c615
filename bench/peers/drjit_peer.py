#!/usr/bin/env python3
"""clshade-bench's Dr.Jit peer: the shading model traced with Dr.Jit's LLVM backend.

clshade-bench runs this once per round, with a directory that holds the scene (scene.json) and
the samples (px.f32 ... nz.f32: raw little-endian float32 planes), and reads the JSON it prints
on stdout. Standalone:

    python3 drjit_peer.py --data DIR --variant squaring --warmup 1 --repetitions 5

Each evaluation converts the numpy planes to Dr.Jit arrays, traces the model (the light loop
unrolled in Python, as Dr.Jit's tracing wants it: every light becomes straight-line code in one
fused kernel), evaluates it with dr.eval + dr.sync_thread, and converts the rgb back to numpy.
The warm-up evaluations compile the kernel (or load it from Dr.Jit's kernel cache on disk,
~/.drjit) and are reported as build time; the timed ones hit the in-memory cache.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

FLT_MIN = 1.17549435e-38
PLANES = ("px", "py", "pz", "nx", "ny", "nz")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, help="directory with scene.json and the planes")
    p.add_argument("--variant", choices=("squaring", "pow"), required=True)
    p.add_argument("--warmup", type=int, default=1, help="untimed evaluations first")
    p.add_argument("--repetitions", type=int, default=1, help="timed evaluations")
    p.add_argument("--output", help="write the last evaluation's rgb here (float32, 3/sample)")
    return p.parse_args()


def shade(dr, Float, Array3f, scene, P, N, variant):
    """The model of clshade's README, with one material: returns the rgb as an Array3f."""
    shininess = scene["shininess"]
    if variant == "squaring":
        # A Python int exponent: Dr.Jit unrolls it into squarings and products while tracing.
        exponent = int(shininess)

        def spec_power(x):
            return dr.power(x, exponent)

        def cone_power(x, e):
            # Per-light Python floats: multiplies where integral, exp2(e log2 x) elsewhere.
            return dr.power(x, e)

    else:
        # An opaque (runtime) exponent: dr.power takes its general path, exp2(p log2 x), for
        # every value, and the kernel does not depend on the shininess. log2(0) is -inf, and
        # 0 * -inf is NaN, so x = 0 gets 0^p (1 for p = 0) by selection.
        p = dr.opaque(Float, shininess)
        zero_to_p = 0.0**shininess

        def spec_power(x):
            return dr.select(x > 0, dr.power(x, p), zero_to_p)

        def cone_power(x, e):
            # Inside the cone x > cos(cutoff) >= 0: no zero to guard.
            return dr.power(x, Float(e))

    n2 = dr.squared_norm(N)
    N = N * dr.select(n2 > 0, 1.0 / dr.sqrt(n2), 0.0)
    E = Array3f(*scene["eye"]) - P
    e2 = dr.squared_norm(E)
    E = E * dr.select(e2 > 0, 1.0 / dr.sqrt(e2), 0.0)
    n_dot_e = dr.dot(N, E)

    amb = Array3f(0.0)
    dif = Array3f(0.0)
    spe = Array3f(0.0)
    for light in scene["lights"]:
        if light["type"] == "directional":
            L = Array3f(*light["dir"])
            weight = Float(1.0)
        else:
            W = Array3f(*light["pos"]) - P
            d2 = dr.squared_norm(W)
            d = dr.sqrt(d2)
            L = W * dr.select(d > 0, 1.0 / d, 0.0)
            kc, kl, kq = light["att"]
            weight = 1.0 / dr.maximum(kc + kl * d + kq * d2, FLT_MIN)
            if light["type"] == "spot" and light["has_cone"]:
                cs = dr.minimum(-dr.dot(L, Array3f(*light["dir"])), 1.0)
                weight = weight * dr.select(
                    cs > light["cos_cutoff"], cone_power(cs, light["exponent"]), 0.0
                )
        n_dot_l = dr.dot(N, L)
        lit = dr.select(n_dot_l > 0, weight, 0.0)
        if scene["blinn"]:
            H = L + E
            h2 = dr.squared_norm(H)
            x = dr.select(h2 > 0, dr.dot(N, H) / dr.sqrt(h2), 0.0)
        else:
            x = 2.0 * n_dot_l * n_dot_e - dr.dot(L, E)
        spec = spec_power(dr.clip(x, 0.0, 1.0))
        amb += weight * Array3f(*light["ambient"])
        dif += (lit * n_dot_l) * Array3f(*light["color"])
        spe += (lit * spec) * Array3f(*light["color"])

    ke, ka, kd, ks = (Array3f(*scene[k]) for k in ("ke", "ka", "kd", "ks"))
    return ke + ka * (Array3f(*scene["global_ambient"]) + amb) + kd * dif + ks * spe


def main():
    args = parse_args()
    with open(os.path.join(args.data, "scene.json")) as f:
        scene = json.load(f)
    shininess = scene["shininess"]
    if args.variant == "squaring" and shininess != int(shininess):
        print(json.dumps({"skipped": f"shininess {shininess} is not an integer"}))
        return 0

    import drjit as dr

    if not dr.has_backend(dr.JitBackend.LLVM):
        print("drjit_peer.py: Dr.Jit's LLVM backend is unavailable (no libLLVM found)",
              file=sys.stderr)
        return 3
    from drjit.llvm import Array3f, Float

    count = scene["count"]
    planes = {}
    for name in PLANES:
        planes[name] = np.fromfile(os.path.join(args.data, name + ".f32"), dtype="<f4")
        if planes[name].size != count:
            raise SystemExit(f"drjit_peer.py: {name}.f32 holds {planes[name].size} values, "
                             f"expected {count}")

    dr.set_flag(dr.JitFlag.KernelHistory, True)
    results = {
        "drjit_version": dr.__version__,
        "numpy_version": np.__version__,
        "threads": dr.thread_count(),
        "fast_math": bool(dr.flag(dr.JitFlag.FastMath)),
        "samples": count,
        "build_seconds": [],
        "kernel_cache_disk": [],
        "kernel_seconds": [],
        "trace_seconds": [],
        "end_to_end_seconds": [],
    }
    rgb = None
    for i in range(args.warmup + args.repetitions):
        dr.kernel_history()  # clears it
        t0 = time.perf_counter()
        P = Array3f(planes["px"], planes["py"], planes["pz"])
        N = Array3f(planes["nx"], planes["ny"], planes["nz"])
        dr.eval(P, N)
        dr.sync_thread()
        t1 = time.perf_counter()
        colour = shade(dr, Float, Array3f, scene, P, N, args.variant)
        t2 = time.perf_counter()
        dr.eval(colour)
        dr.sync_thread()
        t3 = time.perf_counter()
        rgb = np.ascontiguousarray(colour.numpy().T, dtype=np.float32)
        t4 = time.perf_counter()
        if i < args.warmup:
            # Tracing, code generation, compilation (or the kernel cache) and one run.
            results["build_seconds"].append(t3 - t1)
            kernels = dr.kernel_history([dr.KernelType.JIT])
            results["kernel_cache_disk"].append(any(k["cache_disk"] for k in kernels))
        else:
            results["kernel_seconds"].append(t3 - t2)
            results["trace_seconds"].append(t2 - t1)
            results["end_to_end_seconds"].append(t4 - t0)
        del P, N, colour
    if args.output and rgb is not None:
        rgb.tofile(args.output)
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
