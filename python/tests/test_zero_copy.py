"""Arrays reach the library in place where they can, and are converted (correctly) where not.

last_stats["input_addresses"] is what the extension module handed to the C++ API, read from
the array it received, and last_stats["converted_inputs"] what the package copied first.
"""

import numpy as np
import pytest

import clshade
from support import assert_within, bound, random_samples, random_scene

N = 1000


@pytest.fixture(scope="module")
def scene_dict():
    return random_scene(3)


@pytest.fixture(scope="module")
def scene(scene_dict):
    return clshade.Scene.from_dict(scene_dict)


@pytest.fixture(scope="module")
def samples():
    return random_samples(4, N)


def address(a):
    return a.__array_interface__["data"][0]


def test_c_contiguous_float32_and_index_arrays_are_used_in_place(ctx, scene, samples):
    p, n, m = samples
    mask = np.ones(N, np.bool_)
    for materials in (m, m.astype(np.uint16)):
        ctx.shade(scene, p, n, materials, mask)
        stats = ctx.last_stats
        assert stats["converted_inputs"] == []
        assert stats["input_addresses"] == {"positions": address(p), "normals": address(n),
                                            "materials": address(materials),
                                            "mask": address(mask)}


def test_a_view_that_is_c_contiguous_is_used_in_place(ctx, scene, samples):
    p, n, m = samples
    ctx.shade(scene, p[100:200], n[100:200], m[100:200])
    assert ctx.last_stats["converted_inputs"] == []
    assert ctx.last_stats["input_addresses"]["positions"] == address(p) + 100 * 12


def converted_variants(a):
    """The same values as float64, strided, Fortran-ordered, big-endian and float16-exact."""
    strided = np.zeros((2 * len(a), 3), np.float32)
    strided[::2] = a
    wide = np.zeros((len(a), 4), np.float32)
    wide[:, :3] = a
    return {
        "float64": a.astype(np.float64),
        "every other row": strided[::2],
        "xyzw columns": wide[:, :3],
        "fortran order": np.asfortranarray(a),
        "big-endian": a.astype(">f4"),
    }


@pytest.mark.parametrize("variant", ["float64", "every other row", "xyzw columns",
                                     "fortran order", "big-endian"])
def test_other_layouts_are_converted_and_give_the_same_result(ctx, scene, scene_dict, samples,
                                                              variant):
    p, n, m = samples
    expected = ctx.shade(scene, p, n, m, specialise="always")
    vp = converted_variants(p)[variant]
    vn = converted_variants(n)[variant]
    got = ctx.shade(scene, vp, vn, m, specialise="always")
    stats = ctx.last_stats
    assert stats["converted_inputs"] == ["positions", "normals"]
    assert stats["input_addresses"]["positions"] != address(vp)
    # The conversion is exact here (the values are float32 to begin with), so the library sees
    # the same inputs: the same bits.
    np.testing.assert_array_equal(got, expected)
    ref = clshade.shade_reference(scene, vp, vn, m)
    assert_within(got, ref, bound("precise", ref, scene_dict) + 1e-6, variant)


def test_float64_positions_are_rounded_to_float32(ctx, scene, samples):
    p, n, m = samples
    p64 = p.astype(np.float64) + 1e-9  # not representable in float32
    got = ctx.shade(scene, p64, n, m, specialise="always")
    np.testing.assert_array_equal(got, ctx.shade(scene, p64.astype(np.float32), n, m,
                                                 specialise="always"))


def test_lists_are_accepted(ctx, scene, samples):
    p, n, m = samples
    got = ctx.shade(scene, p[:5].tolist(), n[:5].tolist(), m[:5].tolist())
    assert ctx.last_stats["converted_inputs"] == ["positions", "normals", "materials"]
    np.testing.assert_array_equal(got, ctx.shade(scene, p[:5], n[:5], m[:5]))


class DLPackOnly:
    """Exposes an array through DLPack alone, as other array libraries do."""

    def __init__(self, a):
        self._a = a

    def __dlpack__(self, **kwargs):
        return self._a.__dlpack__(**kwargs)

    def __dlpack_device__(self):
        return self._a.__dlpack_device__()


class ArrayInterfaceOnly:
    """Exposes an array through the NumPy array interface alone."""

    def __init__(self, a):
        self._a = a
        self.__array_interface__ = a.__array_interface__


@pytest.mark.parametrize("wrap", [DLPackOnly, ArrayInterfaceOnly])
def test_dlpack_and_array_interface_objects_are_used_in_place(ctx, scene, samples, wrap):
    p, n, m = samples
    expected = ctx.shade(scene, p, n, m, specialise="always")
    got = ctx.shade(scene, wrap(p), wrap(n), wrap(m), specialise="always")
    stats = ctx.last_stats
    assert stats["converted_inputs"] == []
    assert stats["input_addresses"]["positions"] == address(p)
    assert stats["input_addresses"]["materials"] == address(m)
    np.testing.assert_array_equal(got, expected)


def test_torch_cpu_tensors_are_used_in_place(ctx, scene, samples):
    torch = pytest.importorskip(
        "torch", reason="PyTorch is not installed in this environment (it is optional; "
        "`pip install torch` to run this test)")
    p, n, m = samples
    tp, tn = torch.from_numpy(p.copy()), torch.from_numpy(n.copy())
    tm = torch.from_numpy(m.astype(np.int32))  # torch has no uint32 before 2.3: converted
    got = ctx.shade(scene, tp, tn, tm, specialise="always")
    stats = ctx.last_stats
    assert stats["converted_inputs"] == ["materials"]
    assert stats["input_addresses"]["positions"] == tp.data_ptr()
    assert stats["input_addresses"]["normals"] == tn.data_ptr()
    np.testing.assert_array_equal(got, ctx.shade(scene, p, n, m, specialise="always"))
    # A float64 tensor and a strided one are converted.
    ctx.shade(scene, tp.double(), tn[:, :].t().contiguous().t(), tm)
    assert ctx.last_stats["converted_inputs"] == ["positions", "normals", "materials"]


def test_outputs_are_new_arrays_owned_by_python(ctx, scene, samples):
    p, n, m = samples
    a = ctx.shade(scene, p, n, m)
    b = ctx.shade(scene, p, n, m)
    assert address(a) != address(b)
    assert a.flags.c_contiguous and a.flags.writeable
    a[:] = 0  # writable, and independent of b
    assert np.any(b != 0)


def test_out_receives_the_colour_without_a_new_array(ctx, scene, samples):
    p, n, m = samples
    expected = ctx.shade(scene, p, n, m, specialise="always")
    buf = np.full((N, 3), np.nan, np.float32)
    assert ctx.shade(scene, p, n, m, specialise="always", out=buf) is buf
    np.testing.assert_array_equal(buf, expected)
    buf[:] = np.nan
    both = ctx.shade(scene, p, n, m, specialise="always", aovs=True, out=buf)
    assert both["rgb"] is buf
    np.testing.assert_array_equal(buf, expected)


def read_only(shape):
    a = np.zeros(shape, np.float32)
    a.setflags(write=False)
    return a


@pytest.mark.parametrize("make,match", [
    (lambda: np.zeros((N - 1, 3), np.float32),
     rf"out: expected a writable C-contiguous \({N}, 3\) float32 array, got shape \({N - 1}, 3\)"),
    (lambda: np.zeros((N, 3), np.float64), "dtype float64"),
    (lambda: np.zeros((N, 6), np.float32)[:, :3], "not C-contiguous"),
    (lambda: read_only((N, 3)), "read-only"),
    (lambda: [[0.0] * 3] * N, "out: expected a NumPy array, got list"),
])
def test_bad_out_arrays(ctx, scene, samples, make, match):
    """Refused before anything runs: the statistics are still the previous call's."""
    p, n, m = samples
    out = make()
    before = ctx.last_stats
    with pytest.raises(clshade.InputError, match=match):
        ctx.shade(scene, p, n, m, out=out)
    assert ctx.last_stats is before


def test_out_must_not_overlap_the_inputs(ctx, scene, samples):
    p, n, m = samples
    pc = p.copy()
    with pytest.raises(clshade.InputError, match="out: overlaps positions"):
        ctx.shade(scene, pc, n, m, out=pc)


def test_recycled_output_memory_never_shows_an_earlier_result(ctx, scene):
    # Large outputs (1 MiB and up) are recycled once NumPy releases them: the next call of the
    # same size gets that memory back, still holding the earlier colours. Every element must be
    # written again, background samples (mask 0) included, which must read exactly 0.
    n = 200_000  # 2.4 MB of rgb: recycled
    p1, n1, _ = random_samples(11, n)
    p2, n2, _ = random_samples(12, n)
    mask = np.ones(n, np.bool_)
    mask[::7] = False
    first = ctx.shade(scene, p1, n1)
    assert np.all(first[::7] != 0), "the earlier result must be non-zero where the mask is 0"
    expected = ctx.shade(scene, p2, n2, mask=mask, out=np.empty((n, 3), np.float32))
    address = first.__array_interface__["data"][0]
    del first
    second = ctx.shade(scene, p2, n2, mask=mask)
    assert second.__array_interface__["data"][0] == address, "the memory was not recycled"
    assert np.all(second[::7] == 0)
    np.testing.assert_array_equal(second, expected)
    # Arrays still referenced are never handed out again.
    third = ctx.shade(scene, p1, n1)
    assert third.__array_interface__["data"][0] != second.__array_interface__["data"][0]
