"""G-buffers and images on disk."""

import re
import shutil
import struct
import subprocess

import numpy as np
import pytest

import clshade


def write_exr(path, width, height, channels):
    """A minimal uncompressed scanline OpenEXR file, written from the format's specification
    (not by clshade): `channels` maps names to (height, width) float32 arrays."""
    names = sorted(channels)  # the channel list and each line's data are in name order

    def attribute(name, kind, value):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value

    chlist = b"".join(n.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for n in names)
    window = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    header = b"".join([
        attribute("channels", "chlist", chlist + b"\0"),
        attribute("compression", "compression", b"\0"),
        attribute("dataWindow", "box2i", window),
        attribute("displayWindow", "box2i", window),
        attribute("lineOrder", "lineOrder", b"\0"),
        attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
        attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
        attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)),
    ]) + b"\0"
    start = 8 + len(header) + 8 * height
    line_bytes = 4 * width * len(names)
    offsets = b"".join(struct.pack("<Q", start + y * (8 + line_bytes)) for y in range(height))
    lines = b"".join(
        struct.pack("<ii", y, line_bytes)
        + b"".join(channels[n][y].astype("<f4").tobytes() for n in names)
        for y in range(height))
    with open(path, "wb") as f:
        f.write(b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + header + offsets + lines)


@pytest.fixture
def gbuffer_file(tmp_path):
    w, h = 7, 5
    rng = np.random.default_rng(3)
    planes = {c: rng.uniform(-2, 2, (h, w)).astype(np.float32)
              for c in ("P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z")}
    planes["material"] = rng.integers(0, 3, (h, w)).astype(np.float32)
    planes["A"] = (rng.uniform(0, 1, (h, w)) > 0.3).astype(np.float32)
    path = tmp_path / "gbuffer.exr"
    write_exr(path, w, h, planes)
    return path, w, h, planes


def test_read_gbuffer_reads_the_channels_in_scanline_order(gbuffer_file):
    path, w, h, planes = gbuffer_file
    g = clshade.read_gbuffer(path)
    assert (g["width"], g["height"]) == (w, h)
    for key, prefix in (("positions", "P"), ("normals", "N")):
        assert g[key].shape == (w * h, 3) and g[key].dtype == np.float32
        for j, axis in enumerate("XYZ"):
            np.testing.assert_array_equal(g[key][:, j], planes[f"{prefix}.{axis}"].reshape(-1))
    np.testing.assert_array_equal(g["materials"], planes["material"].reshape(-1))
    np.testing.assert_array_equal(g["mask"], (planes["A"] != 0).reshape(-1))


def test_a_gbuffer_from_a_file_shades_like_its_arrays(ctx, gbuffer_file):
    path, w, h, planes = gbuffer_file
    g = clshade.read_gbuffer(path)
    scene = clshade.Scene.embedded("default")
    rgb = ctx.shade(scene, g["positions"], g["normals"], g["materials"], g["mask"])
    assert ctx.last_stats["converted_inputs"] == []
    assert np.all(rgb[g["mask"] == 0] == 0)
    assert np.any(rgb[g["mask"] == 1] > 0)


def test_write_gbuffer_round_trips(tmp_path):
    g = clshade.demo_gbuffer(40, 30)
    assert g["positions"].shape == (1200, 3) and g["materials"].dtype == np.uint32
    assert g["mask"].dtype == np.uint8 and 0 < g["mask"].sum() < 1200
    clshade.write_gbuffer(tmp_path / "g.exr", g)
    back = clshade.read_gbuffer(tmp_path / "g.exr")
    for key in ("positions", "normals", "materials", "mask", "width", "height"):
        np.testing.assert_array_equal(back[key], g[key], err_msg=key)
    # Without the optional channels they come back as None.
    clshade.write_gbuffer(tmp_path / "bare.exr", {k: g[k] for k in
                                                  ("positions", "normals", "width", "height")})
    bare = clshade.read_gbuffer(tmp_path / "bare.exr")
    assert bare["materials"] is None and bare["mask"] is None


def test_demo_gbuffer_states_one_range_for_every_bad_size():
    # The image needs at least one pixel and at most 16384 a side: a size on either side of that
    # range is refused with the same range in the message, before anything is ray cast.
    for bad in (0, -3, 16385, 10**6):
        with pytest.raises(clshade.InputError, match=r"outside \[1, 16384\]"):
            clshade.demo_gbuffer(bad, 5)
        with pytest.raises(clshade.InputError, match=r"outside \[1, 16384\]"):
            clshade.demo_gbuffer(5, bad)
    assert clshade.demo_gbuffer(1, 1)["positions"].shape == (1, 3)


def read_with_oiiotool(path):
    """Every channel of the image as OpenImageIO's command-line tool prints it (a decoder that is
    not clshade's writer): (channel names, (height, width, channels) float64 values, printed
    with 9 decimals; 8-bit files as their codes)."""
    tool = shutil.which("oiiotool")
    if tool is None:
        pytest.skip("oiiotool is not installed (Debian: openimageio-tools, which "
                    "scripts/install-deps.sh installs)")
    info = subprocess.run([tool, "--info", "-v", str(path)], check=True, capture_output=True,
                          text=True).stdout
    names = re.search(r"channel list: (.*)", info).group(1).split(", ")
    dump = subprocess.run([tool, "--dumpdata", str(path)], check=True, capture_output=True,
                          text=True).stdout
    pixels = {}
    for m in re.finditer(r"Pixel \((\d+), (\d+)\): ([^\n]*)", dump):
        # 8-bit files print the codes, then the normalised values in parentheses.
        values = m.group(3).split("(")[0].split()
        pixels[int(m.group(2)), int(m.group(1))] = [float(v) for v in values]
    h, w = max(pixels)[0] + 1, max(x for _, x in pixels) + 1
    values = np.array([[pixels[y, x] for x in range(w)] for y in range(h)])
    return names, values


def test_write_image_png_is_clamped_srgb_8_bit(tmp_path):
    w, h = 16, 4
    rgb = np.linspace(-0.2, 1.2, w * h * 3, dtype=np.float32).reshape(w * h, 3)
    clshade.write_image(tmp_path / "out.png", rgb, w, h)
    names, values = read_with_oiiotool(tmp_path / "out.png")
    assert names == ["R", "G", "B"] and values.shape == (h, w, 3)
    got = values.reshape(-1, 3)
    x = np.clip(rgb.astype(np.float64), 0, 1)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    want = np.round(255 * srgb)
    # One code of rounding either way at the boundaries between codes.
    assert np.max(np.abs(got.astype(int) - want)) <= 1


def test_write_image_exr_is_linear_float_with_the_aovs(ctx, tmp_path):
    g = clshade.demo_gbuffer(24, 16)
    out = ctx.shade(clshade.Scene.embedded("default"), g["positions"], g["normals"],
                    g["materials"], g["mask"], aovs=True, cull_threshold=0.0)
    assert set(out) == {"rgb", "ambient", "diffuse", "specular", "lights"}
    clshade.write_image(tmp_path / "out.exr", out, 24, 16)
    names, values = read_with_oiiotool(tmp_path / "out.exr")
    values = values.reshape(-1, len(names))
    # Linear float32 values, printed with 9 decimals: equal to that precision.
    layers = {"rgb": ["R", "G", "B"], "lights": ["lights"]}
    for term in ("ambient", "diffuse", "specular"):
        layers[term] = [f"{term}.{c}" for c in "RGB"]
    for term, channels in layers.items():
        got = values[:, [names.index(c) for c in channels]]
        want = out[term].reshape(len(got), -1).astype(np.float64)
        np.testing.assert_allclose(got, want, rtol=0, atol=6e-10, err_msg=term)
    assert out["rgb"].max() > 0.1
    # An (height, width, 3) array is the same image.
    clshade.write_image(tmp_path / "hw.exr", out["rgb"].reshape(16, 24, 3), 24, 16)
    np.testing.assert_array_equal(read_with_oiiotool(tmp_path / "hw.exr")[1].reshape(-1, 3),
                                  values[:, :3])
