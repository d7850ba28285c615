"""Context.shade against shade_reference in every mode, AOVs, materials, masks and options."""

import numpy as np
import pytest

import clshade
from support import (assert_within, away_from_discontinuities, bound, half_rounded,
                     random_samples, random_scene)

N = 4099  # not a multiple of any vector width: the padded tail is shaded too

MODES = [
    ("reference", False),
    ("precise", False),
    ("fast", False),
    ("precise", True),
    ("fast", True),
]


@pytest.fixture(scope="module")
def scene_dict_51():
    return random_scene(51)


def mode_name(precision, half):
    return precision + ("+half" if half else "")


def shade_and_reference(ctx, scene_dict, seed, precision, half, **options):
    scene = clshade.Scene.from_dict(scene_dict)
    p, n, m = random_samples(seed, N, len(scene_dict["materials"]))
    out = ctx.shade(scene, p, n, m, precision=precision, half_storage=half, aovs=True, **options)
    # Half storage's bound is stated against the reference on the half-rounded inputs.
    rp, rn = (half_rounded(p), half_rounded(n)) if half else (p, n)
    ref = clshade.shade_reference(scene, rp, rn, m, aovs=True)
    keep = away_from_discontinuities(scene_dict, rp, rn)
    assert keep.mean() > 0.95, "the margin should leave out only a few samples"
    return out, ref, keep, rp, m


@pytest.mark.parametrize("model", ["phong", "blinn"])
@pytest.mark.parametrize("shape", ["vector", "scalar"])
@pytest.mark.parametrize("precision,half", MODES, ids=[mode_name(*m) for m in MODES])
def test_every_mode_is_within_its_documented_bound(ctx, precision, half, shape, model):
    # The tolerance is docs/NUMERICS.md's bound for the mode (support.bound), per channel: it is
    # the contract the C++ suites hold the kernels to, so the binding must not lose anything.
    scene_dict = random_scene(11 if model == "phong" else 12, specular_model=model)
    # The generic kernel: one program per mode and shape for all the scenes (the specialised
    # kernels are held to the same bound below and in the other tests).
    out, ref, keep, rp, m = shade_and_reference(ctx, scene_dict, 5, precision, half, shape=shape,
                                                specialise="never")
    assert ctx.last_stats["shape"] == shape
    for term in ("rgb", "ambient", "diffuse", "specular"):
        assert out[term].dtype == np.float32 and out[term].shape == (N, 3)
        tol = bound(mode_name(precision, half), ref[term], scene_dict, rp, m)
        assert_within(out[term][keep], ref[term][keep], tol[keep],
                      f"{mode_name(precision, half)} {shape} {model} {term}")


@pytest.mark.parametrize("precision,half", MODES, ids=[mode_name(*m) for m in MODES])
@pytest.mark.parametrize("specialise", [False, "when-ready", True, "always"])
def test_every_policy_is_within_the_bound(ctx, specialise, precision, half):
    # Whichever kernel the policy picks is held to the mode's bound of docs/NUMERICS.md.
    scene_dict = random_scene(21)
    out, ref, keep, rp, m = shade_and_reference(ctx, scene_dict, 6, precision, half,
                                                specialise=specialise)
    tol = bound(mode_name(precision, half), ref["rgb"], scene_dict, rp, m)
    assert_within(out["rgb"][keep], ref["rgb"][keep], tol[keep], f"specialise={specialise!r}")


def test_rgb_is_the_sum_of_the_terms_and_only_rgb_is_clamped(ctx):
    scene_dict = random_scene(31, clamp=True)
    for light in scene_dict["lights"]:
        light["color"] = [4.0 * c for c in light["color"]]  # terms beyond 1, to be clamped
    scene = clshade.Scene.from_dict(scene_dict)
    p, n, m = random_samples(7, N)
    out = ctx.shade(scene, p, n, m, aovs=True)
    total = out["ambient"].astype(np.float64) + out["diffuse"] + out["specular"]
    assert total.max() > 1.5, "the test needs terms that sum beyond 1"
    assert out["rgb"].min() >= 0 and out["rgb"].max() <= 1
    # Three float32 terms summed in some order: a few ulp of the sum apart from the double sum.
    assert_within(out["rgb"], np.clip(total, 0, 1), 4 * 2.0**-24 * np.abs(total) + 1e-30,
                  "rgb against clamp(ambient + diffuse + specular)")
    assert out["specular"].max() > 1, "the separate terms are never clamped"


def test_the_colour_alone_is_the_aovs_rgb(ctx):
    # Bit for bit: the same program on the same inputs (docs/NUMERICS.md, bit equality).
    scene = clshade.Scene.from_dict(random_scene(32))
    p, n, m = random_samples(8, N)
    rgb = ctx.shade(scene, p, n, m, specialise="always")
    both = ctx.shade(scene, p, n, m, specialise="always", aovs=True)
    assert isinstance(rgb, np.ndarray) and rgb.shape == (N, 3) and rgb.dtype == np.float32
    assert set(both) == {"rgb", "ambient", "diffuse", "specular"}
    np.testing.assert_array_equal(rgb, both["rgb"])


def test_stats_say_which_kernel_shaded(ctx):
    # "always" waits for the scene's own kernel and "never" keeps the generic one; the two give
    # the same bits (the tiering contract, docs/NUMERICS.md), so only the flag tells them apart.
    scene = clshade.Scene.from_dict(random_scene(33))
    p, n, m = random_samples(9, N)
    specialised = ctx.shade(scene, p, n, m, specialise="always")
    assert ctx.last_stats["specialised"] is True
    generic = ctx.shade(scene, p, n, m, specialise="never")
    assert ctx.last_stats["specialised"] is False
    np.testing.assert_array_equal(specialised, generic)


def test_material_indices_pick_the_materials(ctx):
    # Independent of the reference: a sample with material k is shaded as it is in a scene whose
    # only material is k. Two float results, each within the precise bound of the exact value:
    # within twice the bound of each other (a different scene may be a different program, so
    # not the same bits).
    scene_dict = random_scene(41, materials=4)
    scene = clshade.Scene.from_dict(scene_dict)
    p, n, m = random_samples(9, N, 4)
    out = ctx.shade(scene, p, n, m)
    for k in range(4):
        alone = dict(scene_dict, materials=[scene_dict["materials"][k]])
        single = ctx.shade(clshade.Scene.from_dict(alone), p, n).astype(np.float64)
        tol = 2 * bound("precise", single, alone)
        assert_within(out[m == k], single[m == k], tol[m == k], f"material {k}")


def test_16_and_32_bit_and_converted_indices_agree(ctx):
    scene = clshade.Scene.from_dict(random_scene(42, materials=3))
    p, n, m = random_samples(10, N)
    a = ctx.shade(scene, p, n, m.astype(np.uint32), specialise="always")
    b = ctx.shade(scene, p, n, m.astype(np.uint16), specialise="always")
    c = ctx.shade(scene, p, n, m.astype(np.int64), specialise="always")
    assert ctx.last_stats["converted_inputs"] == ["materials"]
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    # Without indices every sample has material 0.
    zero = ctx.shade(scene, p, n, specialise="always")
    np.testing.assert_array_equal(zero, ctx.shade(scene, p, n, np.zeros(N, np.uint16),
                                                  specialise="always"))


@pytest.mark.parametrize("dtype", [np.bool_, np.uint8])
def test_masked_out_samples_get_zero_and_the_rest_is_unchanged(ctx, scene_dict_51, dtype):
    scene = clshade.Scene.from_dict(scene_dict_51)
    p, n, m = random_samples(11, N)
    mask = (np.arange(N) % 3 != 0).astype(dtype)
    off = ~mask.astype(bool)
    out = ctx.shade(scene, p, n, m, mask, aovs=True, specialise="always")
    assert ctx.last_stats["converted_inputs"] == []
    # The same call with every sample in the mask: the same program on the same inputs, so the
    # samples in the mask get the same bits.
    full = ctx.shade(scene, p, n, m, np.ones(N, dtype), aovs=True, specialise="always")
    for term in out:
        assert np.all(out[term][off] == 0), term
        np.testing.assert_array_equal(out[term][~off], full[term][~off], err_msg=term)
    ref = clshade.shade_reference(scene, p, n, m, mask)
    assert np.all(ref[off] == 0)


def test_nan_in_masked_out_samples_is_never_looked_at(ctx, scene_dict_51):
    # docs/NUMERICS.md: masked-out samples are neither rejected nor counted. The samples in the
    # mask stay within the precise bound (not necessarily the same bits: a vector of lanes that
    # holds a NaN may take another path through the kernel).
    scene = clshade.Scene.from_dict(scene_dict_51)
    p, n, m = random_samples(11, N)
    mask = np.arange(N) % 3 != 0
    p = p.copy()
    p[~mask] = np.nan
    out = ctx.shade(scene, p, n, m, mask, nonfinite="reject")
    assert ctx.last_stats["nonfinite_samples"] == 0
    assert np.all(out[~mask] == 0)
    ref = clshade.shade_reference(scene, p, n, m, mask)
    keep = mask & away_from_discontinuities(scene_dict_51, np.nan_to_num(p), n)
    assert_within(out[keep], ref[keep], bound("precise", ref, scene_dict_51)[keep], "masked")


def test_a_mask_of_other_integers_means_non_zero(ctx):
    scene = clshade.Scene.embedded("default")
    p, n, _ = random_samples(12, 64, 1)
    mask = np.arange(64, dtype=np.int32) % 2 * 7
    out = ctx.shade(scene, p, n, mask=mask)
    assert ctx.last_stats["converted_inputs"] == ["mask"]
    np.testing.assert_array_equal(out, ctx.shade(scene, p, n, mask=mask != 0))


def test_nonfinite_zero_shades_them_black_and_counts_them(ctx):
    scene = clshade.Scene.from_dict(random_scene(61))
    p, n, m = random_samples(13, N)
    n = n.copy()
    n[[3, 100, 4000]] = np.inf
    with pytest.raises(clshade.InputError, match="3 samples have non-finite"):
        ctx.shade(scene, p, n, m)
    out = ctx.shade(scene, p, n, m, nonfinite="zero")
    assert ctx.last_stats["nonfinite_samples"] == 3
    assert np.all(out[[3, 100, 4000]] == 0)
    assert np.count_nonzero(np.all(out == 0, axis=1)) == 3


def test_culling_stays_within_the_threshold_and_reports_lights(ctx):
    # docs/CULLING.md: every channel within T of the unculled result plus the precision bound.
    scene_dict = random_scene(71, lights=(12, 4, 0))
    for light in scene_dict["lights"]:
        light["range"] = 1.2
    scene = clshade.Scene.from_dict(scene_dict)
    p, n, m = random_samples(14, N)
    p = (p * 6).astype(np.float32)  # wider than the ranges, so that tiles miss lights
    t = 0.01
    culled = ctx.shade(scene, p, n, m, cull_threshold=t, aovs=True)
    stats = ctx.last_stats
    assert stats["tiles"] > 0 and stats["cull_bound"] <= t
    assert culled["lights"].dtype == np.uint32 and culled["lights"].shape == (N,)
    assert culled["lights"].max() <= scene.light_count
    assert culled["lights"].mean() < scene.light_count, "ranges this short must cull lights"
    unculled = ctx.shade(scene, p, n, m, aovs=True)
    assert "lights" not in unculled
    ref = clshade.shade_reference(scene, p, n, m)
    keep = away_from_discontinuities(scene_dict, p, n)
    # Precise bound, plus the range window's absolute error (docs/NUMERICS.md, "The range
    # window": 32 * 2^-24 times the term magnitude, bounded here by the unwindowed terms).
    tol = bound("precise", ref, scene_dict) + 32 * 2.0**-24 * (np.abs(ref) + 1)
    assert_within(culled["rgb"][keep], unculled["rgb"][keep].astype(np.float64),
                  (t + 2 * tol)[keep], "culled against unculled")


def test_culling_at_zero_without_ranges_is_the_unculled_result(ctx):
    # docs/CULLING.md: T = 0 without ranges is the unculled path, bit for bit.
    scene = clshade.Scene.from_dict(random_scene(72))
    p, n, m = random_samples(15, N)
    culled = ctx.shade(scene, p, n, m, cull_threshold=0, specialise="always")
    np.testing.assert_array_equal(culled, ctx.shade(scene, p, n, m, specialise="always"))


def test_origin_given_shades_offsets_as_the_scene_at_the_origin(ctx):
    # The same geometry 1e6 away, given as offsets from an origin there: within the precise
    # bound of the scene at the origin (docs/NUMERICS.md, large world coordinates).
    scene_dict = random_scene(81, lights=(2, 1, 1))
    # Scene values are float32: the eye and the lights on a grid of 1/8, which 2^20 + x keeps
    # exactly (float32's spacing there is 1/8).
    far = 2.0**20
    scene_dict["eye"] = [round(v * 8) / 8 for v in scene_dict["eye"]]
    for light in scene_dict["lights"]:
        if "position" in light:
            light["position"] = [round(v * 8) / 8 for v in light["position"]]
    moved = dict(scene_dict, eye=[v + far for v in scene_dict["eye"]], lights=[])
    for light in scene_dict["lights"]:
        light = dict(light)
        if "position" in light:
            light["position"] = [v + far for v in light["position"]]
        moved["lights"].append(light)
    p, n, m = random_samples(16, N)
    out = ctx.shade(clshade.Scene.from_dict(moved), p, n, m, origin=(far, far, far))
    ref = clshade.shade_reference(clshade.Scene.from_dict(scene_dict), p, n, m)
    keep = away_from_discontinuities(scene_dict, p, n)
    assert_within(out[keep], ref[keep], bound("precise", ref, scene_dict)[keep],
                  "origin_mode given")


def test_no_samples_give_empty_outputs(ctx):
    scene = clshade.Scene.embedded("default")
    empty = np.zeros((0, 3), np.float32)
    out = ctx.shade(scene, empty, empty, aovs=True)
    assert all(a.shape == (0, 3) for a in out.values())
    assert clshade.shade_reference(scene, empty, empty).shape == (0, 3)


def test_memory_budget_chunks_give_the_same_bits(ctx):
    # docs/NUMERICS.md: chunked streaming against one dispatch is bit-identical.
    scene = clshade.Scene.from_dict(random_scene(91))
    p, n, m = random_samples(17, N)
    whole = ctx.shade(scene, p, n, m, specialise="always")
    chunked = ctx.shade(scene, p, n, m, specialise="always", memory_budget_bytes=16 * 1024)
    np.testing.assert_array_equal(whole, chunked)


@pytest.mark.parametrize("precision", ["precise", "fast"])
def test_every_vector_width_is_within_the_bound_and_32_gives_the_bits_of_16(ctx, precision):
    # Each width is held to the mode's bound of docs/NUMERICS.md (widths take different hardware
    # estimates, so their bits may differ); 32 samples per work-item are two blocks of 16 that
    # share the light loop with the same per-lane arithmetic, so they give the bits of 16.
    scene_dict = random_scene(93)
    outs = {}
    for w in (2, 4, 8, 16, 32):
        out, ref, keep, rp, m = shade_and_reference(ctx, scene_dict, 19, precision, False,
                                                    shape="vector", vector_width=w,
                                                    specialise="always")
        assert ctx.last_stats["vector_width"] == w
        tol = bound(precision, ref["rgb"], scene_dict, rp, m)
        assert_within(out["rgb"][keep], ref["rgb"][keep], tol[keep], f"{precision} width {w}")
        outs[w] = out
    for key in outs[16]:
        np.testing.assert_array_equal(outs[32][key], outs[16][key], err_msg=key)


def test_prepare_builds_the_program_shade_then_uses(ctx):
    scene = clshade.Scene.from_dict(random_scene(92))
    info = ctx.prepare(scene, "fast", specialise="always")
    assert info["source"] in ("memory", "disk", "built")
    assert ctx.prepare(scene, "fast", specialise="always")["source"] == "memory"
    p, n, m = random_samples(18, 256)
    ctx.shade(scene, p, n, m, precision="fast", specialise="always")
    assert ctx.last_stats["build_seconds"] == 0
