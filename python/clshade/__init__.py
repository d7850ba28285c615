"""clshade: OpenCL shading kernels over NumPy arrays.

Given sample points (positions, normals and a material index per sample) and a scene
(materials, lights, the eye and a global ambient light), clshade computes the colour of every
sample on an OpenCL device (ambient + Lambert + Phong or Blinn-Phong over directional, point and
spot lights), and includes a double-precision host reference to check the device's results.

    import clshade
    ctx = clshade.Context()                       # CLSHADE_DEVICE, else the first GPU, else a CPU
    scene = clshade.Scene.load("scene.json")      # the JSON scene format (docs/SCENE_FORMAT.md)
    rgb = ctx.shade(scene, positions, normals)    # (N, 3) float32 in, (N, 3) float32 out
    ref = clshade.shade_reference(scene, positions, normals)   # (N, 3) float64

Arrays may be NumPy arrays, PyTorch CPU tensors, or any object with ``__dlpack__``, the array
interface or the buffer protocol. C-contiguous float32 positions and normals (and uint16 or
uint32 material indices, bool or uint8 masks) are handed to the library as they are, without a
copy; anything else is converted first, and ``Context.last_stats["converted_inputs"]`` names
what was. Errors are ``InputError`` (a ValueError: bad scenes, arrays or options, named),
``DeviceError`` and ``OpenCLError`` (RuntimeErrors), all subclasses of ``clshade.Error``.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import threading
import time
from collections.abc import Mapping

import numpy as np

from . import _core
from ._core import DeviceError, Error, InputError, OpenCLError

__version__: str = _core.__version__

# The background builder that the wheel carries beside the module (python/CMakeLists.txt).
_builder = os.path.join(os.path.dirname(os.path.abspath(__file__)), "clshade-builder")
if os.access(_builder, os.X_OK):
    _core.set_background_builder_path(_builder)
del _builder

__all__ = [
    "__version__",
    "Context",
    "DeviceError",
    "Error",
    "InputError",
    "OpenCLError",
    "Scene",
    "demo_gbuffer",
    "devices",
    "read_gbuffer",
    "shade_reference",
    "write_gbuffer",
    "write_image",
]

# DLPack's device type for ordinary host memory (kDLCPU).
_DLPACK_CPU = 1


# ---------------------------------------------------------------------------------------------
# Arrays: what the C++ API reads in place, and conversions for everything else.


def _as_array(value, name):
    """`value` as a NumPy array, sharing its memory wherever the object allows it."""
    if isinstance(value, np.ndarray):
        return value
    if value is None:
        raise InputError(f"{name}: expected an array, got None")
    if hasattr(value, "__dlpack__"):
        device = getattr(value, "__dlpack_device__", None)
        if device is not None:
            kind = device()[0]
            if kind != _DLPACK_CPU:
                raise InputError(
                    f"{name}: the array is in the memory of a device (DLPack device type "
                    f"{kind}); clshade reads host memory: move it to the CPU first "
                    "(e.g. tensor.cpu())")
        try:
            return np.from_dlpack(value)
        except (TypeError, ValueError, BufferError, RuntimeError) as e:
            raise InputError(f"{name}: cannot read {type(value).__name__} through DLPack: {e}"
                             ) from None
    try:
        return np.asarray(value)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name}: expected an array, got {type(value).__name__} ({e})") from None


def _in_place(a, dtypes):
    """Whether the C++ API can read `a` as it is: one of `dtypes` in native byte order,
    C-contiguous and aligned."""
    return (a.dtype.isnative and any(a.dtype == d for d in dtypes) and a.flags.c_contiguous
            and a.flags.aligned)


def _vec3(value, name, converted, n=None):
    a = _as_array(value, name)
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"{name}: expected an (N, 3) array, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"{name}: expected ({n}, 3) like positions, got shape {a.shape}")
    if a.dtype.kind not in "fiu":
        raise InputError(f"{name}: expected real numbers (float32 is used in place), "
                         f"got dtype {a.dtype}")
    if _in_place(a, (np.float32,)):
        return a
    converted.append(name)
    return np.array(a, dtype=np.float32, order="C", copy=True)


def _materials(value, n, converted):
    """(materials_u16, materials_u32) for the C++ API, at most one of them not None."""
    if value is None:
        return None, None
    a = _as_array(value, "materials")
    if a.ndim != 1 or a.shape[0] != n:
        raise InputError(f"materials: expected ({n},) material indices, one per sample, "
                         f"got shape {a.shape}")
    if a.dtype.kind not in "iu":
        raise InputError(f"materials: expected uint16 or uint32 indices, got dtype {a.dtype}")
    if _in_place(a, (np.uint16,)):
        return a, None
    if _in_place(a, (np.uint32,)):
        return None, a
    if a.size:
        lo, hi = int(a.min()), int(a.max())
        if lo < 0:
            i = int(np.argmax(a < 0))
            raise InputError(f"materials: sample {i} has the negative index {int(a[i])}")
        if hi > 0xFFFFFFFF:
            i = int(np.argmax(a > 0xFFFFFFFF))
            raise InputError(f"materials: sample {i} has the index {int(a[i])}, beyond 32 bits")
    converted.append("materials")
    return None, np.array(a, dtype=np.uint32, order="C", copy=True)


def _mask(value, n, converted):
    if value is None:
        return None
    a = _as_array(value, "mask")
    if a.ndim != 1 or a.shape[0] != n:
        raise InputError(f"mask: expected ({n},) values, one per sample, got shape {a.shape}")
    if a.dtype == np.bool_ and a.flags.c_contiguous:
        return a.view(np.uint8)  # the same bytes: 0 or 1
    if _in_place(a, (np.uint8,)):
        return a
    if a.dtype.kind not in "biu":
        raise InputError(f"mask: expected bool or uint8 (0: background), got dtype {a.dtype}")
    converted.append("mask")
    return np.ascontiguousarray(a != 0).view(np.uint8)


def _check_out(out, arrays):
    """Checks the caller's output array: the library writes 3 N float32 into it, in place, so
    it must be exactly that, writable, and apart from every input."""
    n = arrays[0].shape[0]
    if not isinstance(out, np.ndarray):
        raise InputError(f"out: expected a NumPy array, got {type(out).__name__}")
    if out.shape != (n, 3) or not _in_place(out, (np.float32,)) or not out.flags.writeable:
        why = [f"shape {out.shape}", f"dtype {out.dtype}"]
        if not out.dtype.isnative:
            why.append("non-native byte order")
        if not out.flags.c_contiguous:
            why.append("not C-contiguous")
        if not out.flags.aligned:
            why.append("not aligned")
        if not out.flags.writeable:
            why.append("read-only")
        raise InputError(f"out: expected a writable C-contiguous ({n}, 3) float32 array, got "
                         + ", ".join(why))
    for name, a in zip(("positions", "normals", "materials", "materials", "mask"), arrays):
        if a is not None and np.may_share_memory(out, a):
            raise InputError(f"out: overlaps {name}")


def _samples(positions, normals, materials, mask):
    converted = []
    p = _vec3(positions, "positions", converted)
    n = p.shape[0]
    nrm = _vec3(normals, "normals", converted, n)
    m16, m32 = _materials(materials, n, converted)
    msk = _mask(mask, n, converted)
    return (p, nrm, m16, m32, msk), converted


# ---------------------------------------------------------------------------------------------
# Options.


def _string(name, value, choices):
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a string ({choices}), got {type(value).__name__}")
    return value


def _flag(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: expected True or False, got {type(value).__name__}")
    return bool(value)


def _count(name, value, maximum, minimum=0):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}")
    if not minimum <= value <= maximum:
        raise InputError(f"{name}: {value} is outside [{minimum}, {maximum}]")
    return int(value)


def _number(name, value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    return float(value)


def _options(precision="precise", half_storage=False, shape="auto", specialise=True,
             nonfinite="reject", origin_mode=None, origin=None, cull_threshold=None,
             cull_tile_size=0, image_width=0, cull_normal_cone=True, memory_budget_bytes=0,
             vector_width=0):
    o = _core.ShadeOptions()
    # The C++ parsers raise InputError for unknown names, listing the valid ones.
    o.precision = _string("precision", precision, "'reference', 'precise' or 'fast'")
    o.shape = _string("shape", shape, "'auto', 'vector' or 'scalar'")
    if isinstance(specialise, (bool, np.bool_)):
        o.specialise = "when-ready" if specialise else "never"
    else:
        o.specialise = _string("specialise", specialise,
                               "True, False, 'never', 'when-ready' or 'always'")
    o.nonfinite = _string("nonfinite", nonfinite, "'reject' or 'zero'")
    o.half_storage = _flag("half_storage", half_storage)
    if origin is not None:
        try:
            xyz = [_number("origin", v) for v in origin]
        except TypeError:
            raise TypeError("origin: expected three numbers") from None
        if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
            raise InputError(f"origin: expected three finite numbers, got {origin!r}")
        o.origin = tuple(xyz)
        if origin_mode is None:
            origin_mode = "given"
    if origin_mode is None:
        origin_mode = "none"
    o.origin_mode = _string("origin_mode", origin_mode, "'none', 'given' or 'auto'")
    if origin is not None and origin_mode != "given":
        raise InputError(f"origin: only meaningful with origin_mode='given', not '{origin_mode}'")
    if origin is None and origin_mode == "given":
        raise InputError("origin_mode='given' needs origin=(x, y, z)")
    if cull_threshold is None:
        o.cull_threshold = -1.0
    else:
        t = _number("cull_threshold", cull_threshold)
        if not (math.isfinite(t) and t >= 0):
            raise InputError(f"cull_threshold: expected a finite number >= 0 (None: no culling), "
                             f"got {cull_threshold!r}")
        o.cull_threshold = t
    o.cull_tile_size = _count("cull_tile_size", cull_tile_size, 4096)
    o.image_width = _count("image_width", image_width, 2**62)
    o.cull_normal_cone = _flag("cull_normal_cone", cull_normal_cone)
    o.memory_budget_bytes = _count("memory_budget_bytes", memory_budget_bytes, 2**62)
    width = _count("vector_width", vector_width, 32)
    if width not in (0, 2, 4, 8, 16, 32):
        raise InputError(f"vector_width: {width} is not 0 (the device's), 2, 4, 8, 16 or 32")
    o.vector_width = width
    return o


# ---------------------------------------------------------------------------------------------
# Devices, scenes, contexts.


def devices():
    """Every OpenCL device of every platform, in platform then device order.

    Returns a list of dicts with the keys ``platform`` and ``name`` (the platform's and the
    device's names), ``type`` ("cpu", "gpu" or "other"), ``index`` (``"P:D"``, a selector for
    ``Context``), ``driver_version``, ``device_version``, ``opencl_c_version``, ``fp64``,
    ``compute_units``, ``global_memory_bytes`` and ``max_alloc_bytes``. Raises DeviceError when
    no OpenCL platform is installed (the message says how to install one).
    """
    return _core.devices()


def _path(name, value):
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a path (str or os.PathLike), got {type(value).__name__}")
    path = os.fspath(value)
    if not isinstance(path, str):
        raise TypeError(f"{name}: expected a str path, got {type(path).__name__}")
    return path


def _json_default(value):
    # NumPy scalars and arrays inside a scene dict, e.g. {"eye": np.array([0, 1, 5])}.
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a JSON value")


class Scene:
    """A validated scene: materials, lights, the eye, the global ambient light, the specular
    model and the clamp flag (the JSON format of docs/SCENE_FORMAT.md).

    Make one with ``Scene.load(path)``, ``Scene.from_json(text)``, ``Scene.from_dict(d)`` or
    ``Scene.embedded(name)``; every one raises InputError naming the file (or source), the JSON
    path and the bad value. Scenes are immutable: change ``scene.to_dict()`` and make a new one.
    """

    __slots__ = ("_scene",)

    def __init__(self, *args, **kwargs):
        raise TypeError("use Scene.load(path), Scene.from_json(text), Scene.from_dict(d) or "
                        "Scene.embedded(name)")

    @classmethod
    def _wrap(cls, core):
        scene = object.__new__(cls)
        scene._scene = core
        return scene

    @classmethod
    def load(cls, path):
        """Loads a JSON scene file."""
        return cls._wrap(_core.Scene.from_json_file(_path("path", path)))

    @classmethod
    def from_json(cls, text, source_name="<string>"):
        """Parses a scene from JSON text; `source_name` starts the error messages."""
        if isinstance(text, (bytes, bytearray)):
            text = bytes(text).decode("utf-8", errors="surrogateescape")
        if not isinstance(text, str):
            raise TypeError(f"text: expected a str, got {type(text).__name__}")
        if not isinstance(source_name, str):
            raise TypeError(f"source_name: expected a str, got {type(source_name).__name__}")
        try:
            text.encode("utf-8")
        except UnicodeEncodeError:
            raise InputError(f"{source_name}: the scene text is not valid UTF-8") from None
        return cls._wrap(_core.Scene.from_json_string(text, source_name))

    @classmethod
    def from_dict(cls, d):
        """Makes a scene from a dict in the JSON format's structure (lists or NumPy arrays for
        vectors), e.g. the result of ``to_dict()``."""
        if not isinstance(d, Mapping):
            raise TypeError(f"d: expected a dict, got {type(d).__name__}")
        try:
            text = json.dumps(d, allow_nan=False, default=_json_default)
        except ValueError as e:
            raise InputError(f"<dict>: {e} (NaN and infinities are not scene values)") from None
        except TypeError as e:
            raise InputError(f"<dict>: {e}") from None
        return cls._wrap(_core.Scene.from_json_string(text, "<dict>"))

    @classmethod
    def embedded(cls, name="default"):
        """A scene built into the library: see ``Scene.embedded_names()``."""
        return cls._wrap(_core.Scene.embedded(_string("name", name, "see Scene.embedded_names()")))

    @staticmethod
    def embedded_names():
        """The names of the scenes built into the library (``"default"``, ...)."""
        return list(_core.Scene.embedded_names())

    def to_json(self):
        """The scene as JSON text, every key written (defaults included)."""
        return self._scene.to_json()

    def to_dict(self):
        """The scene as a dict of the JSON format; ``Scene.from_dict`` reads it back."""
        return json.loads(self._scene.to_json())

    @property
    def light_count(self):
        return self._scene.light_count

    @property
    def material_count(self):
        return self._scene.material_count

    def __eq__(self, other):
        if not isinstance(other, Scene):
            return NotImplemented
        return self.to_json() == other.to_json()

    __hash__ = None

    def __repr__(self):
        return (f"<clshade.Scene: {self.material_count} materials, {self.light_count} lights, "
                f"{self.to_dict()['specular_model']}>")


class Context:
    """An OpenCL context and queue on one device, with the programs built for it.

    ``device``: None (the ``CLSHADE_DEVICE`` environment variable, else the first GPU, else the
    first CPU device), ``"P:D"`` (platform and device index, as ``devices()`` lists them),
    ``"gpu"``, ``"cpu"``, or a case-insensitive part of "<platform name> <device name>". Raises
    DeviceError when nothing matches or no OpenCL platform is installed.

    Several threads may shade on one Context at once: the GIL is released while shading, and
    the calls run on the device one at a time.
    """

    def __init__(self, device=None):
        if device is not None and not isinstance(device, str):
            raise TypeError(f"device: expected None or a str selector, got {type(device).__name__}")
        self._ctx = _core.Context(device or "")
        self._local = threading.local()
        self._last = None

    @property
    def device(self):
        """The device, as a dict with the keys of ``devices()``."""
        return self._ctx.device

    @property
    def last_stats(self):
        """Statistics of the last ``shade`` call this thread made on this Context (of the last
        call on it from any thread, where this one made none); None before the first.

        A dict: ``samples``, ``lights``, ``kernel_seconds`` (device time of the kernels, None
        where the queue cannot profile), ``total_seconds`` (the C++ call, transfers included),
        ``build_seconds`` (getting programs ready: 0 when they were), ``binding_seconds`` (the
        whole Python call, argument checks and output allocation included), ``vector_width``,
        ``shape``, ``nonfinite_samples``, ``tiles``, ``mean_lights``, ``cull_bound``,
        ``cull_seconds``, ``precision``, ``converted_inputs`` (the arguments that had to be
        converted, i.e. copied, before the call: empty when every array was used in place) and
        ``input_addresses`` (the address of each array handed to the library).
        """
        stats = getattr(self._local, "stats", None)
        return stats if stats is not None else self._last

    def shade(self, scene, positions, normals, materials=None, mask=None, precision="precise",
              aovs=False, cull_threshold=None, *, half_storage=False, shape="auto",
              specialise=True, nonfinite="reject", origin_mode=None, origin=None,
              cull_tile_size=0, image_width=0, cull_normal_cone=True, memory_budget_bytes=0,
              vector_width=0, out=None):
        """Shades every sample on the device.

        Arguments:
          scene: a ``clshade.Scene``.
          positions, normals: (N, 3) arrays of numbers. C-contiguous float32 is used in place;
            other dtypes, byte orders and strides are converted to it first. Normals need not
            be unit length.
          materials: None (material 0 everywhere) or (N,) indices into the scene's materials:
            uint16 or uint32 in place, other integer dtypes converted.
          mask: None or (N,) bool or uint8; samples where it is 0 (False) are background and
            get 0.
          precision: "precise" (float32, the default), "fast" (float32 with cheaper
            approximations) or "reference" (double on the device); the bounds of each are in
            docs/NUMERICS.md.
          aovs: False returns the colour alone; True a dict with "rgb", "ambient" (emission
            included), "diffuse" and "specular", each (N, 3) float32 (the terms are never
            clamped), and with culling "lights", (N,) uint32: the lights each sample evaluated.
          cull_threshold: None (every sample evaluates every light) or T >= 0: lights that
            cannot matter to a tile of samples are left out, each output channel staying within
            T of the unculled result plus the precision's bound (docs/CULLING.md).

        Keyword-only, mirroring the C++ ShadeOptions:
          half_storage: positions, normals and outputs stored as 16-bit halves on the device
            (precise and fast only).
          shape: "auto", "vector" (samples in SIMD lanes) or "scalar" (one per work-item).
          specialise: True or "when-ready" (a kernel compiled for the scene's features once it
            is built in the background), "always" (wait for it), False or "never" (the generic
            kernel).
          nonfinite: "reject" (NaN or infinite positions or normals raise InputError) or
            "zero" (those samples get 0 and are counted in last_stats["nonfinite_samples"]).
          origin_mode, origin: "none" (world positions as given), "given" with
            origin=(x, y, z) (positions relative to that double-precision point; implied by
            origin) or "auto" (rebased on the samples' centre in double).
          cull_tile_size: samples per culling tile, a power of two in [16, 4096]; 0: 256.
          image_width: the samples form a row-major image of this width (tiles are then screen
            tiles); 0: an arbitrary point set.
          cull_normal_cone: also cull lights behind every sample of a tile.
          memory_budget_bytes: device memory one dispatch may use; larger inputs are shaded
            in chunks, with identical results. 0: a quarter of the largest allocation.
          vector_width: samples per work-item of the vector shape: 0 (the device's), 2, 4, 8,
            16 or 32 (two blocks of 16).
          out: None (a new array), or a writable C-contiguous (N, 3) float32 array that
            receives the colour and is returned (or is the dict's "rgb"): a loop over frames
            then reuses one array for it. It must not overlap the inputs.

        Returns (N, 3) float32 linear RGB, or the dict above with aovs=True. Raises InputError
        for bad arguments (wrong shapes or dtypes, unknown option names, material indices
        beyond the scene's table, non-finite samples), before anything runs; DeviceError or
        OpenCLError when the device fails. Unknown keywords raise TypeError.
        """
        t0 = time.perf_counter()
        if not isinstance(scene, Scene):
            raise TypeError(f"scene: expected a clshade.Scene, got {type(scene).__name__}")
        aovs = _flag("aovs", aovs)
        options = _options(precision, half_storage, shape, specialise, nonfinite, origin_mode,
                           origin, cull_threshold, cull_tile_size, image_width, cull_normal_cone,
                           memory_budget_bytes, vector_width)
        arrays, converted = _samples(positions, normals, materials, mask)
        if out is not None:
            _check_out(out, arrays)
        culled = cull_threshold is not None
        outputs, stats = self._ctx.shade(scene._scene, *arrays, options, aovs, aovs and culled,
                                         out)
        if out is not None:
            outputs["rgb"] = out
        stats["precision"] = precision
        stats["converted_inputs"] = converted
        stats["binding_seconds"] = time.perf_counter() - t0
        self._local.stats = stats
        self._last = stats
        return outputs if aovs else outputs["rgb"]

    def prepare(self, scene, precision="precise", *, half_storage=False, shape="auto",
                specialise=True, cull_threshold=None):
        """Builds (or loads from the caches) the program ``shade`` would use for this scene and
        these options, so that the first ``shade`` compiles nothing. Returns a dict: ``source``
        ("memory", "disk" or "built"), ``seconds``, ``build_seconds``, ``first_launch_seconds``,
        ``store_seconds`` and ``stored`` (written to the on-disk program cache)."""
        if not isinstance(scene, Scene):
            raise TypeError(f"scene: expected a clshade.Scene, got {type(scene).__name__}")
        options = _options(precision, half_storage, shape, specialise,
                           cull_threshold=cull_threshold)
        return self._ctx.prepare(scene._scene, options)

    def start_background_builder(self, wait_seconds=0.0):
        """Starts the background builder of specialised programs for this device now, rather
        than at the first build that needs one, and keeps it while the process lives: its own
        start-up (the driver's first compile of a process, about 1 s more than a later compile
        on PoCL 3.1) then comes before the first new feature set, not with it. For interactive
        use: once, at start-up. Waits up to ``wait_seconds`` for the start-up to finish and
        returns whether it has; False at once where no helper builds (``CLSHADE_BUILDER`` set
        to ``thread`` or ``wait``, no helper installed, no disk cache). Raises ValueError for
        a negative or non-finite wait."""
        if isinstance(wait_seconds, bool) or not isinstance(wait_seconds, (int, float)):
            raise TypeError("wait_seconds: expected a number of seconds, got "
                            f"{type(wait_seconds).__name__}")
        return self._ctx.start_background_builder(float(wait_seconds))

    def __repr__(self):
        d = self.device
        return f"<clshade.Context on {d['name']!r} ({d['type']}, {d['index']})>"


def shade_reference(scene, positions, normals, materials=None, mask=None, *, aovs=False):
    """The shading model in double precision on the host, one sample at a time: the ground
    truth that every precision mode's bound is stated against (docs/NUMERICS.md).

    Takes the arguments of ``Context.shade`` (positions and normals are converted to float32
    first, as the device receives them). Returns (N, 3) float64, or with aovs=True a dict with
    "rgb", "ambient", "diffuse" and "specular", each (N, 3) float64. Masked-out samples get 0.
    Single-threaded: meant for checking, not for speed.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: expected a clshade.Scene, got {type(scene).__name__}")
    aovs = _flag("aovs", aovs)
    arrays, _ = _samples(positions, normals, materials, mask)
    out = _core.shade_reference(scene._scene, *arrays, aovs)
    return out if aovs else out["rgb"]


def read_gbuffer(path):
    """Reads an OpenEXR G-buffer (channels P.X P.Y P.Z and N.X N.Y N.Z, or Blender's
    <layer>.Position.* and <layer>.Normal.*; optional ``material`` and ``A``).

    Returns a dict: ``positions`` and ``normals`` ((N, 3) float32, scanline order), ``materials``
    ((N,) uint32, or None without a material channel), ``mask`` ((N,) uint8, 0 where A == 0, or
    None without an A channel), ``width`` and ``height`` (N = width * height). Raises InputError
    naming the file for missing channels or a damaged file.
    """
    return _core.read_gbuffer(_path("path", path))


def write_gbuffer(path, gbuffer):
    """Writes a G-buffer as OpenEXR with the channels ``read_gbuffer`` reads: P.X P.Y P.Z,
    N.X N.Y N.Z, and ``material`` and ``A`` where the dict has them.

    `gbuffer`: a dict like ``read_gbuffer``'s: ``positions`` and ``normals`` ((N, 3)),
    ``width`` and ``height`` (N = width * height), optional ``materials`` ((N,) integers) and
    ``mask`` ((N,) bool or uint8; None or absent for none).
    """
    path = _path("path", path)
    if not isinstance(gbuffer, Mapping):
        raise TypeError(f"gbuffer: expected a dict, got {type(gbuffer).__name__}")
    missing = [k for k in ("positions", "normals", "width", "height") if k not in gbuffer]
    if missing:
        raise InputError(f"gbuffer: missing keys {missing}")
    w = _count("width", gbuffer["width"], 1 << 20)
    h = _count("height", gbuffer["height"], 1 << 20)
    converted = []
    p = _vec3(gbuffer["positions"], "positions", converted)
    if p.shape[0] != w * h:
        raise InputError(f"positions: expected ({w * h}, 3) for a {w} x {h} G-buffer, "
                         f"got shape {p.shape}")
    n = _vec3(gbuffer["normals"], "normals", converted, p.shape[0])
    m16, m32 = _materials(gbuffer.get("materials"), p.shape[0], converted)
    if m16 is not None:
        m32 = m16.astype(np.uint32)
    mask = _mask(gbuffer.get("mask"), p.shape[0], converted)
    _core.write_gbuffer(path, p, n, m32, mask, w, h)


def demo_gbuffer(width=800, height=600, eye=None):
    """The G-buffer of the demo geometry behind ``clshade render`` (spheres on a ground plane,
    ray cast on the host) seen from `eye` (default: the embedded default scene's eye), as a dict
    like ``read_gbuffer``'s. Material indices refer to ``Scene.embedded("default")``."""
    w = _count("width", width, 16384, minimum=1)
    h = _count("height", height, 16384, minimum=1)
    if eye is None:
        eye = Scene.embedded("default").to_dict()["eye"]
    xyz = [_number("eye", v) for v in eye]
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
        raise InputError(f"eye: expected three finite numbers, got {eye!r}")
    return _core.demo_gbuffer(w, h, tuple(xyz))


_LAYER_NAMES = ("rgb", "ambient", "diffuse", "specular", "lights")


def _image_layer(name, value, width, height, channels):
    a = _as_array(value, name)
    pixels = width * height
    shapes = [(pixels, channels), (height, width, channels)] if channels > 1 else \
        [(pixels,), (height, width)]
    if a.shape not in shapes:
        want = " or ".join(str(s) for s in shapes)
        raise InputError(f"{name}: expected shape {want} for a {width} x {height} image, "
                         f"got shape {a.shape}")
    if a.dtype.kind not in "fiu":
        raise InputError(f"{name}: expected real numbers, got dtype {a.dtype}")
    if not _in_place(a, (np.float32,)):
        a = np.array(a, dtype=np.float32, order="C", copy=True)
    return a.reshape(-1)


def write_image(path, rgb, width, height):
    """Writes an image chosen by the extension of `path`: ``.exr`` (linear float32) or ``.png``
    (clamped to [0, 1], sRGB-encoded, 8-bit).

    `rgb`: an (N, 3) or (height, width, 3) array with N = width * height, in scanline order; or
    the dict that ``Context.shade(..., aovs=True)`` returns, whose "ambient", "diffuse" and
    "specular" become the EXR channels ambient.R/G/B and so on, and "lights" the channel
    ``lights`` (PNG: the colour only). The file is written beside `path` and renamed, so a
    failure leaves no partial file. Raises InputError for an unsupported extension, an
    unwritable path or arrays of the wrong shape.
    """
    path = _path("path", path)
    w = _count("width", width, 1 << 20)
    h = _count("height", height, 1 << 20)
    if w == 0 or h == 0:
        raise InputError(f"write_image: width and height must be positive, got {w} x {h}")
    if isinstance(rgb, Mapping):
        unknown = [k for k in rgb if k not in _LAYER_NAMES]
        if unknown or "rgb" not in rgb:
            raise InputError(f"rgb: a dict needs the key 'rgb' and may have "
                             f"{', '.join(_LAYER_NAMES[1:])}; got keys {sorted(map(str, rgb))}")
        layers = []
        for name in _LAYER_NAMES:
            if name in rgb:
                channels = 1 if name == "lights" else 3
                prefix = "" if name == "rgb" else name
                layers.append((prefix, _image_layer(name, rgb[name], w, h, channels), channels))
    else:
        layers = [("", _image_layer("rgb", rgb, w, h, 3), 3)]
    _core.write_image(path, w, h, layers)
