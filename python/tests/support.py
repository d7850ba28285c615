"""Random scenes and samples, and the precision bounds of docs/NUMERICS.md, for the tests.

Everything here is written from the documents (the model in README.md, the bounds in
docs/NUMERICS.md), not from clshade's code: the bounds are evaluated per output channel from the
reference value, the scene's largest exponent and, for the reference mode, the channel's term
magnitude.
"""

import numpy as np

FLT_MIN = np.finfo(np.float32).tiny
# docs/NUMERICS.md, "Where the bounds do not hold": samples this close (in cosine units) to
# n.L = 0 or to a spot cone's edge may fall on the other side in float than in double, which
# changes the result by a whole term; the random-scene tests leave them out.
DISCONTINUITY_MARGIN = 1e-5


def random_scene(seed, specular_model="phong", lights=(2, 2, 1), materials=3,
                 shininess_max=64.0, clamp=False):
    """A scene dict with (point, spot, directional) lights around the unit cube and several
    materials: integer and fractional shininess in [1, shininess_max], spot exponents up to 16
    (the ranges the C++ random-scene suites use)."""
    rng = np.random.default_rng(seed)

    def colour(lo, hi):
        return [float(v) for v in rng.uniform(lo, hi, 3)]

    def around(r_lo, r_hi):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        return [float(v) for v in 0.5 + rng.uniform(r_lo, r_hi) * d]

    mats = []
    for i in range(materials):
        shininess = float(rng.integers(1, int(shininess_max) + 1))
        if i % 2:
            shininess = float(rng.uniform(1.0, shininess_max))
        mats.append({"name": f"m{i}", "ambient": colour(0, 0.3), "diffuse": colour(0.1, 0.9),
                     "specular": colour(0, 0.8), "emission": colour(0, 0.05),
                     "shininess": shininess})
    out = []
    n_point, n_spot, n_dir = lights
    for _ in range(n_point):
        out.append({"type": "point", "position": around(1.0, 2.5), "color": colour(0.5, 2.0),
                    "ambient": colour(0, 0.05),
                    "attenuation": [float(v) for v in (1.0, rng.uniform(0, 0.3),
                                                       rng.uniform(0, 0.1))]})
    for _ in range(n_spot):
        pos = around(1.5, 3.0)
        target = rng.uniform(0, 1, 3)
        out.append({"type": "spot", "position": pos,
                    "direction": [float(t - p) for t, p in zip(target, pos)],
                    "color": colour(0.5, 2.0), "ambient": colour(0, 0.05),
                    "attenuation": [1.0, 0.1, 0.01], "cutoff": float(rng.uniform(20, 60)),
                    "exponent": float(rng.uniform(0, 16))})
    for _ in range(n_dir):
        d = rng.normal(size=3)
        d[1] = -abs(d[1]) - 0.5
        out.append({"type": "directional", "direction": [float(v) for v in d],
                    "color": colour(0.3, 1.0), "ambient": colour(0, 0.05)})
    return {"eye": [0.3, 1.2, 4.5], "ambient": colour(0, 0.2), "specular_model": specular_model,
            "clamp": clamp, "materials": mats, "lights": out}


def random_samples(seed, n, materials=3):
    """Positions in the unit cube, normals of random direction and length (0.5 to 2), and
    material indices in [0, materials)."""
    rng = np.random.default_rng(seed)
    positions = rng.uniform(0, 1, (n, 3)).astype(np.float32)
    normals = rng.normal(size=(n, 3))
    normals *= rng.uniform(0.5, 2.0, (n, 1)) / np.linalg.norm(normals, axis=1, keepdims=True)
    return positions, normals.astype(np.float32), rng.integers(0, materials, n).astype(np.uint32)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def away_from_discontinuities(scene, positions, normals):
    """True for the samples farther than DISCONTINUITY_MARGIN from n.L = 0 for every light and
    from every spot cone's edge."""
    p = positions.astype(np.float64)
    n = _unit(normals.astype(np.float64))
    keep = np.ones(len(p), bool)
    for light in scene["lights"]:
        if light["type"] == "directional":
            L = -_unit(np.asarray(light["direction"], np.float64))[None, :]
        else:
            L = _unit(np.asarray(light["position"], np.float64) - p)
        keep &= np.abs(np.sum(n * L, axis=1)) > DISCONTINUITY_MARGIN
        if light["type"] == "spot" and light["cutoff"] != 180:
            axis = _unit(np.asarray(light["direction"], np.float64))
            cs = -(L @ axis)
            keep &= np.abs(cs - np.cos(np.radians(light["cutoff"]))) > DISCONTINUITY_MARGIN
    return keep


def largest_exponent(scene):
    p = max(m["shininess"] for m in scene["materials"])
    for light in scene["lights"]:
        if light["type"] == "spot" and light["cutoff"] != 180:
            p = max(p, light["exponent"])
    return p


def term_magnitude(scene, positions, materials):
    """Per sample and channel: every term at its largest possible value (n.L = 1, S = 1,
    spot = 1) with the real attenuation; the reference mode's bound is relative to it."""
    p = positions.astype(np.float64)
    mats = scene["materials"]
    idx = np.zeros(len(p), int) if materials is None else np.asarray(materials, int)
    ka = np.array([m["ambient"] for m in mats])[idx]
    kd = np.array([m["diffuse"] for m in mats])[idx]
    ks = np.array([m["specular"] for m in mats])[idx]
    ke = np.array([m.get("emission", [0, 0, 0]) for m in mats])[idx]
    total = np.abs(ke) + ka * np.asarray(scene["ambient"])
    for light in scene["lights"]:
        c = np.asarray(light["color"], np.float64)
        a = np.asarray(light.get("ambient", [0, 0, 0]), np.float64)
        if light["type"] == "directional":
            att = np.ones((len(p), 1))
        else:
            d = np.linalg.norm(np.asarray(light["position"]) - p, axis=1, keepdims=True)
            kc, kl, kq = light.get("attenuation", [0, 0, 1])
            att = 1.0 / np.maximum(kc + kl * d + kq * d * d, FLT_MIN)
        total = total + att * (ka * a + kd * c + ks * c)
    return total


def bound(mode, ref, scene, positions=None, materials=None):
    """The largest |out - ref| docs/NUMERICS.md allows per channel ("Precision modes and their
    bounds"); `mode` is "reference", "precise", "fast", "precise+half" or "fast+half"."""
    p = largest_exponent(scene)
    a = np.abs(ref)
    base = mode.split("+")[0]
    if base == "reference":
        # The float32 outputs are the double results rounded once: 2^-24 relative on top.
        b = (1e-12 * term_magnitude(scene, positions, materials) + 16 * 2.0**-53 * p * a
             + 2.0**-24 * a)
    elif base == "precise":
        b = 64 * 2.0**-23 * (1 + p) * a + 2.0**-24
    else:  # fast: 1/1024 absolute up to 1, 1e-3 relative above
        b = np.where(a <= 1, 1 / 1024, 1e-3 * a) + 16 * 2.0**-24 * p * a
    if mode.endswith("+half"):
        b = b + 2.0**-11 * a + 2.0**-25
    return b


def half_rounded(a):
    """What half storage gives the device: each float rounded to half (nearest even) and back."""
    return np.asarray(a, np.float32).astype(np.float16).astype(np.float32)


def assert_within(out, ref, tol, what):
    """Element by element, naming the worst sample with both values when one is out of bounds."""
    out = np.asarray(out, np.float64)
    excess = np.abs(out - ref) - tol
    if np.all(excess <= 0):
        return
    i = np.unravel_index(np.argmax(excess), excess.shape)
    bad = int(np.sum(excess > 0))
    raise AssertionError(f"{what}: {bad} values beyond the bound; worst at {i}: got {out[i]!r}, "
                         f"reference {ref[i]!r}, bound {tol[i]!r}")
