# Type stubs of the clshade package (python/clshade/__init__.py, whose docstrings say more).
# python/tests/test_api.py checks that every function here has the runtime's parameters.
from os import PathLike
from typing import Any, Literal, Mapping, Optional, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = Any  # NumPy arrays, PyTorch CPU tensors, __dlpack__ or array-interface objects
Path = Union[str, PathLike[str]]
Precision = Literal["reference", "precise", "fast"]
Shape = Literal["auto", "vector", "scalar"]
Specialise = Union[bool, Literal["never", "when-ready", "always"]]
NonFinite = Literal["reject", "zero"]
OriginMode = Literal["none", "given", "auto"]
Float32Array = npt.NDArray[np.float32]
Float64Array = npt.NDArray[np.float64]

class Error(Exception): ...
class InputError(Error, ValueError): ...
class DeviceError(Error, RuntimeError): ...

class OpenCLError(Error, RuntimeError):
    call: str
    code: int
    build_log: str
    build_options: str

class DeviceDict(TypedDict):
    platform: str
    name: str
    type: Literal["cpu", "gpu", "other"]
    index: str
    driver_version: str
    device_version: str
    opencl_c_version: str
    fp64: bool
    compute_units: int
    global_memory_bytes: int
    max_alloc_bytes: int

class GBufferDict(TypedDict):
    positions: Float32Array
    normals: Float32Array
    materials: Optional[npt.NDArray[np.uint32]]
    mask: Optional[npt.NDArray[np.uint8]]
    width: int
    height: int

def devices() -> list[DeviceDict]: ...

class Scene:
    def __init__(self, *args: Any, **kwargs: Any) -> None: ...
    @classmethod
    def load(cls, path: Path) -> Scene: ...
    @classmethod
    def from_json(cls, text: Union[str, bytes], source_name: str = "<string>") -> Scene: ...
    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Scene: ...
    @classmethod
    def embedded(cls, name: str = "default") -> Scene: ...
    @staticmethod
    def embedded_names() -> list[str]: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def light_count(self) -> int: ...
    @property
    def material_count(self) -> int: ...

class Context:
    def __init__(self, device: Optional[str] = None) -> None: ...
    @property
    def device(self) -> DeviceDict: ...
    @property
    def last_stats(self) -> Optional[dict[str, Any]]: ...
    @overload
    def shade(self, scene: Scene, positions: ArrayLike, normals: ArrayLike,
              materials: Optional[ArrayLike] = None, mask: Optional[ArrayLike] = None,
              precision: Precision = "precise", aovs: Literal[False] = False,
              cull_threshold: Optional[float] = None, *, half_storage: bool = False,
              shape: Shape = "auto", specialise: Specialise = True,
              nonfinite: NonFinite = "reject", origin_mode: Optional[OriginMode] = None,
              origin: Optional[Sequence[float]] = None, cull_tile_size: int = 0,
              image_width: int = 0, cull_normal_cone: bool = True,
              memory_budget_bytes: int = 0, vector_width: int = 0,
              out: Optional[Float32Array] = None) -> Float32Array: ...
    @overload
    def shade(self, scene: Scene, positions: ArrayLike, normals: ArrayLike,
              materials: Optional[ArrayLike] = None, mask: Optional[ArrayLike] = None,
              precision: Precision = "precise", aovs: Literal[True] = ...,
              cull_threshold: Optional[float] = None, *, half_storage: bool = False,
              shape: Shape = "auto", specialise: Specialise = True,
              nonfinite: NonFinite = "reject", origin_mode: Optional[OriginMode] = None,
              origin: Optional[Sequence[float]] = None, cull_tile_size: int = 0,
              image_width: int = 0, cull_normal_cone: bool = True,
              memory_budget_bytes: int = 0, vector_width: int = 0,
              out: Optional[Float32Array] = None) -> dict[str, np.ndarray]: ...
    def start_background_builder(self, wait_seconds: float = 0.0) -> bool: ...
    def prepare(self, scene: Scene, precision: Precision = "precise", *,
                half_storage: bool = False, shape: Shape = "auto",
                specialise: Specialise = True,
                cull_threshold: Optional[float] = None) -> dict[str, Any]: ...

@overload
def shade_reference(scene: Scene, positions: ArrayLike, normals: ArrayLike,
                    materials: Optional[ArrayLike] = None, mask: Optional[ArrayLike] = None, *,
                    aovs: Literal[False] = False) -> Float64Array: ...
@overload
def shade_reference(scene: Scene, positions: ArrayLike, normals: ArrayLike,
                    materials: Optional[ArrayLike] = None, mask: Optional[ArrayLike] = None, *,
                    aovs: Literal[True] = ...) -> dict[str, Float64Array]: ...
def read_gbuffer(path: Path) -> GBufferDict: ...
def write_gbuffer(path: Path, gbuffer: Mapping[str, Any]) -> None: ...
def demo_gbuffer(width: int = 800, height: int = 600,
                 eye: Optional[Sequence[float]] = None) -> GBufferDict: ...
def write_image(path: Path, rgb: Union[ArrayLike, Mapping[str, ArrayLike]], width: int,
                height: int) -> None: ...
