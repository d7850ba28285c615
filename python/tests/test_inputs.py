"""Bad input: every argument is checked before anything runs, with an exception that names it."""

import numpy as np
import pytest

import clshade
from support import random_samples

N = 16


@pytest.fixture(scope="module")
def scene():
    return clshade.Scene.embedded("default")


@pytest.fixture
def good():
    p, n, _ = random_samples(1, N, 1)
    return p, n


def raises_before_running(ctx, exc, match, call):
    """`call` raises `exc` matching `match`, and no shading call finished meanwhile."""
    before = ctx.last_stats
    with pytest.raises(exc, match=match) as info:
        call()
    assert ctx.last_stats is before
    return info.value


def test_exception_classes():
    assert issubclass(clshade.InputError, ValueError)
    assert issubclass(clshade.DeviceError, RuntimeError)
    assert issubclass(clshade.OpenCLError, RuntimeError)
    for cls in (clshade.InputError, clshade.DeviceError, clshade.OpenCLError):
        assert issubclass(cls, clshade.Error)
        assert cls.__module__ == "clshade"
    assert not issubclass(clshade.InputError, RuntimeError)


@pytest.mark.parametrize("bad,shape", [
    (np.zeros(N * 3, np.float32), r"\(48,\)"),
    (np.zeros((N, 4), np.float32), r"\(16, 4\)"),
    (np.zeros((N, 3, 1), np.float32), r"\(16, 3, 1\)"),
    (np.float32(1.0), r"\(\)"),
])
def test_positions_of_the_wrong_shape(ctx, scene, good, bad, shape):
    raises_before_running(ctx, clshade.InputError, "positions: expected an \\(N, 3\\) array, "
                          "got shape " + shape, lambda: ctx.shade(scene, bad, good[1]))


def test_normals_of_another_length(ctx, scene, good):
    e = raises_before_running(ctx, clshade.InputError, r"normals: expected \(16, 3\)",
                              lambda: ctx.shade(scene, good[0], good[1][:10]))
    assert "(10, 3)" in str(e)


@pytest.mark.parametrize("dtype", [np.complex64, np.bool_, "U3", object])
def test_positions_that_are_not_real_numbers(ctx, scene, good, dtype):
    bad = np.zeros((N, 3), dtype=dtype)
    raises_before_running(ctx, clshade.InputError, "positions: expected real numbers.*dtype",
                          lambda: ctx.shade(scene, bad, good[1]))


def test_something_that_is_no_array(ctx, scene, good):
    raises_before_running(ctx, clshade.InputError, "normals: expected an array, got None",
                          lambda: ctx.shade(scene, good[0], None))
    raises_before_running(ctx, clshade.InputError, "positions: expected an \\(N, 3\\)",
                          lambda: ctx.shade(scene, [[1, 2]], good[1]))


@pytest.mark.parametrize("materials,match", [
    (np.zeros(N, np.float32), "materials: expected uint16 or uint32 indices, got dtype float32"),
    (np.zeros(N - 1, np.uint32), r"materials: expected \(16,\) .* got shape \(15,\)"),
    (np.zeros((N, 1), np.uint32), r"got shape \(16, 1\)"),
    (np.full(N, -2, np.int64), "materials: sample 0 has the negative index -2"),
])
def test_bad_material_arrays(ctx, scene, good, materials, match):
    raises_before_running(ctx, clshade.InputError, match,
                          lambda: ctx.shade(scene, *good, materials))


def test_material_index_beyond_the_table_names_the_sample(ctx, scene, good):
    m = np.zeros(N, np.uint16)
    m[5] = scene.material_count
    match = f"sample 5: material index {scene.material_count} is beyond"
    raises_before_running(ctx, clshade.InputError, match, lambda: ctx.shade(scene, *good, m))
    with pytest.raises(clshade.InputError, match=match):
        clshade.shade_reference(scene, *good, m)


@pytest.mark.parametrize("mask,match", [
    (np.ones(N, np.float64), "mask: expected bool or uint8.*float64"),
    (np.ones(N + 1, np.bool_), r"mask: expected \(16,\) values.*\(17,\)"),
])
def test_bad_masks(ctx, scene, good, mask, match):
    raises_before_running(ctx, clshade.InputError, match,
                          lambda: ctx.shade(scene, *good, mask=mask))


def test_non_finite_samples_are_rejected_with_the_first_index(ctx, scene, good):
    p = good[0].copy()
    p[7, 1] = np.nan
    raises_before_running(ctx, clshade.InputError, "1 samples have non-finite.*sample 7",
                          lambda: ctx.shade(scene, p, good[1]))


def test_unknown_keywords_are_type_errors(ctx, scene, good):
    for kw in ({"precison": "fast"}, {"half": True}, {"specialize": True}):
        raises_before_running(ctx, TypeError, "unexpected keyword",
                              lambda: ctx.shade(scene, *good, **kw))


@pytest.mark.parametrize("kw,match", [
    ({"precision": "double"}, "unknown precision 'double'"),
    ({"shape": "wide"}, "unknown kernel shape 'wide'"),
    ({"specialise": "sometimes"}, "unknown specialisation policy 'sometimes'"),
    ({"nonfinite": "skip"}, "nonfinite: unknown policy 'skip'"),
    ({"origin_mode": "far"}, "origin_mode: unknown mode 'far'"),
    ({"origin_mode": "given"}, "needs origin="),
    ({"origin": (1, 2, 3), "origin_mode": "auto"}, "only meaningful with origin_mode='given'"),
    ({"origin": (1, 2)}, "origin: expected three finite numbers"),
    ({"cull_threshold": -1}, "cull_threshold: expected a finite number >= 0"),
    ({"cull_threshold": float("nan")}, "cull_threshold"),
    ({"cull_threshold": 0.1, "cull_tile_size": 100}, "cull tile size 100 is not a power of two"),
    ({"vector_width": 3}, "vector_width: 3 is not"),
    ({"vector_width": 64}, r"vector_width: 64 is outside \[0, 32\]"),
    ({"vector_width": 32, "cull_threshold": 0.1, "cull_tile_size": 16},
     "wider than the cull tile of 16"),
    ({"memory_budget_bytes": -1}, r"memory_budget_bytes: -1 is outside"),
    ({"precision": "reference", "half_storage": True}, "alf"),
])
def test_bad_option_values_are_input_errors(ctx, scene, good, kw, match):
    raises_before_running(ctx, clshade.InputError, match, lambda: ctx.shade(scene, *good, **kw))


@pytest.mark.parametrize("kw", [
    {"precision": 1}, {"half_storage": "yes"}, {"shape": None}, {"specialise": 1},
    {"aovs": 1}, {"cull_threshold": "0.1"}, {"cull_tile_size": 16.0}, {"origin": (1, "a", 3)},
])
def test_option_values_of_the_wrong_type_are_type_errors(ctx, scene, good, kw):
    raises_before_running(ctx, TypeError, next(iter(kw)), lambda: ctx.shade(scene, *good, **kw))


def test_scene_must_be_a_scene(ctx, good):
    raises_before_running(ctx, TypeError, "scene: expected a clshade.Scene",
                          lambda: ctx.shade({"eye": [0, 0, 0]}, *good))
    with pytest.raises(TypeError, match="scene: expected a clshade.Scene"):
        clshade.shade_reference("scene.json", *good)


def test_device_selectors():
    with pytest.raises(clshade.DeviceError, match="no OpenCL device matches"):
        clshade.Context("no such device anywhere")
    with pytest.raises(TypeError, match="device: expected None or a str"):
        clshade.Context(0)


class DeviceArray:
    """An array that says, through DLPack, that it lives in a GPU's memory."""

    def __dlpack__(self, **kwargs):
        raise AssertionError("must not be read")

    def __dlpack_device__(self):
        return (2, 0)  # kDLCUDA


def test_arrays_in_device_memory_are_refused_with_how_to_move_them(ctx, scene, good):
    raises_before_running(ctx, clshade.InputError, "positions: the array is in the memory of a "
                          "device.*move it to the CPU", lambda: ctx.shade(scene, DeviceArray(),
                                                                          good[1]))


def test_write_image_checks_its_arguments(tmp_path):
    rgb = np.zeros((12, 3), np.float32)
    with pytest.raises(clshade.InputError, match=r"rgb: expected shape \(12, 3\) or \(3, 4, 3\)"):
        clshade.write_image(tmp_path / "a.png", rgb[:10], 4, 3)
    with pytest.raises(clshade.InputError, match="width and height must be positive"):
        clshade.write_image(tmp_path / "a.png", rgb, 0, 3)
    with pytest.raises(clshade.InputError, match="extension"):
        clshade.write_image(tmp_path / "a.bmp", rgb, 4, 3)
    with pytest.raises(clshade.InputError, match="a dict needs the key 'rgb'"):
        clshade.write_image(tmp_path / "a.exr", {"beauty": rgb}, 4, 3)
    with pytest.raises(TypeError, match="path: expected a path"):
        clshade.write_image(3, rgb, 4, 3)
    assert list(tmp_path.iterdir()) == []


def test_read_gbuffer_of_a_missing_or_damaged_file(tmp_path):
    with pytest.raises(clshade.InputError, match="nothing.exr"):
        clshade.read_gbuffer(tmp_path / "nothing.exr")
    bad = tmp_path / "bad.exr"
    bad.write_bytes(b"v/1\x01" + b"\x00" * 40)
    with pytest.raises(clshade.InputError, match="bad.exr"):
        clshade.read_gbuffer(bad)


@pytest.mark.parametrize("wait", [-1.0, float("nan"), float("inf")])
def test_start_background_builder_rejects_a_negative_or_non_finite_wait(ctx, wait):
    with pytest.raises(ValueError, match="wait_seconds"):
        ctx.start_background_builder(wait)


@pytest.mark.parametrize("wait", ["1", None, True])
def test_start_background_builder_takes_a_number_of_seconds(ctx, wait):
    with pytest.raises(TypeError, match="wait_seconds"):
        ctx.start_background_builder(wait)
