#!/usr/bin/env python3
"""Writes scenes/many-lights.json: the demo geometry lit by 1024 coloured point and spot lights,
each with a finite range, so that light culling has something to cull.

Deterministic (a fixed seed, the standard library only): running it again gives the same file.
The materials are copied from scenes/default.json, because the demo G-buffer's material indices
refer to that table (host/lib/demo_gbuffer.cpp).

usage: scripts/make-many-lights.py [--out scenes/many-lights.json]
"""

import argparse
import colorsys
import json
import math
import os
import random

SEED = 20261214
POINT_LIGHTS = 768
SPOT_LIGHTS = 256

# The demo geometry (host/lib/demo_gbuffer.cpp): a ground square of half-size 8 at y = 0 and
# spheres up to y = 2. Lights are spread over the whole square.
GROUND_HALF_SIZE = 8.0
# The analytic and tessellated spheres of demo_gbuffer.cpp (centre, radius): no light inside one.
SPHERES = [
    ((0.0, 1.0, -1.5), 1.0),
    ((-2.4, 0.8, -0.8), 0.8),
    ((2.4, 0.8, -0.8), 0.8),
    ((0.0, 0.3, 2.4), 0.3),
    ((-1.1, 0.6, 1.0), 0.6),
    ((1.1, 0.6, 1.0), 0.6),
]
CLEARANCE = 0.15


def round_list(values, digits=4):
    return [round(v, digits) for v in values]


def clear_of_spheres(p):
    return all(math.dist(p, c) > r + CLEARANCE for c, r in SPHERES)


def random_position(rng, y_min, y_max):
    while True:
        p = (
            rng.uniform(-GROUND_HALF_SIZE, GROUND_HALF_SIZE),
            rng.uniform(y_min, y_max),
            rng.uniform(-GROUND_HALF_SIZE, GROUND_HALF_SIZE),
        )
        if clear_of_spheres(p):
            return p


def random_color(rng, value):
    # Saturated hues at one value, so that no light outshines the others by its colour alone.
    r, g, b = colorsys.hsv_to_rgb(rng.random(), rng.uniform(0.8, 1.0), 1.0)
    return round_list((value * r, value * g, value * b))


def point_light(rng):
    return {
        "type": "point",
        "position": round_list(random_position(rng, 0.2, 0.9)),
        "color": random_color(rng, rng.uniform(0.8, 1.3)),
        "attenuation": [1.0, 0.0, 8.0],
        "range": round(rng.uniform(1.5, 2.3), 3),
    }


def spot_light(rng):
    # Mostly downwards, tilted up to about 35 degrees, so each spot leaves a pool on the ground.
    tilt = math.radians(rng.uniform(0.0, 35.0))
    azimuth = rng.uniform(0.0, 2.0 * math.pi)
    direction = (
        math.sin(tilt) * math.cos(azimuth),
        -math.cos(tilt),
        math.sin(tilt) * math.sin(azimuth),
    )
    return {
        "type": "spot",
        "position": round_list(random_position(rng, 1.8, 3.0)),
        "direction": round_list(direction),
        "color": random_color(rng, rng.uniform(1.2, 1.8)),
        "attenuation": [1.0, 0.0, 0.5],
        "cutoff": round(rng.uniform(15.0, 30.0), 2),
        "exponent": round(rng.uniform(4.0, 16.0), 2),
        "range": round(rng.uniform(3.0, 3.8), 3),
    }


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(root, "scenes", "many-lights.json"))
    args = parser.parse_args()

    with open(os.path.join(root, "scenes", "default.json"), encoding="utf-8") as f:
        default = json.load(f)

    rng = random.Random(SEED)
    lights = [point_light(rng) for _ in range(POINT_LIGHTS)]
    lights += [spot_light(rng) for _ in range(SPOT_LIGHTS)]
    rng.shuffle(lights)

    scene = {
        "eye": default["eye"],  # the demo G-buffer is rendered from this eye
        "ambient": [0.025, 0.025, 0.03],
        "specular_model": default["specular_model"],
        "clamp": False,
        "materials": default["materials"],
        "lights": lights,
    }
    # One light per line: small enough to embed, and a diff shows which lights changed.
    with open(args.out, "w", encoding="utf-8") as f:
        f.write("{\n")
        for key in ("eye", "ambient", "specular_model", "clamp"):
            f.write(f"  {json.dumps(key)}: {json.dumps(scene[key])},\n")
        f.write('  "materials": [\n')
        f.write(",\n".join("    " + json.dumps(m) for m in scene["materials"]))
        f.write("\n  ],\n")
        f.write('  "lights": [\n')
        f.write(",\n".join("    " + json.dumps(light) for light in scene["lights"]))
        f.write("\n  ]\n}\n")


if __name__ == "__main__":
    main()
