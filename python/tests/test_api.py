"""The package's surface: version, devices, documentation and type stubs."""

import ast
import inspect
import os
import pathlib
import pydoc
import re

import clshade


def test_version_is_the_cmake_projects(repo):
    cmake = (repo / "CMakeLists.txt").read_text()
    version = re.search(r"project\(clshade\s+VERSION\s+([0-9.]+)", cmake).group(1)
    assert clshade.__version__ == version


def test_devices_lists_dicts_that_select_their_device():
    devices = clshade.devices()
    assert devices, "the tests need an OpenCL device"
    for d in devices:
        assert {"platform", "name", "type", "index"} <= set(d)
        assert d["type"] in ("cpu", "gpu", "other")
        assert re.fullmatch(r"\d+:\d+", d["index"])
    first = devices[0]
    ctx = clshade.Context(first["index"])
    assert ctx.device["index"] == first["index"] and ctx.device["name"] == first["name"]
    if first["type"] in ("cpu", "gpu"):
        assert clshade.Context(first["type"]).device["type"] == first["type"]
    part = first["name"].split()[0].lower()
    assert part in clshade.Context(part).device["name"].lower()


def test_the_default_device_follows_clshade_device(monkeypatch):
    first = clshade.devices()[-1]
    monkeypatch.setenv("CLSHADE_DEVICE", first["index"])
    assert clshade.Context().device["index"] == first["index"]
    assert clshade.Context(None).device["index"] == first["index"]


def test_help_tells_what_to_pass():
    text = pydoc.render_doc(clshade.Context.shade, renderer=pydoc.plaintext)
    for word in ("positions", "normals", "(N, 3)", "float32", "materials", "uint16", "mask",
                 "precision", "aovs", "cull_threshold", "half_storage", "specialise",
                 "InputError"):
        assert word in text, word
    for obj in (clshade, clshade.Context, clshade.Scene, clshade.shade_reference,
                clshade.read_gbuffer, clshade.write_image, clshade.devices):
        assert obj.__doc__ and len(obj.__doc__) > 80, obj


def stub_functions():
    """name -> parameter names (with the kind of each) of every function in the stubs."""
    path = pathlib.Path(clshade.__file__).with_name("__init__.pyi")
    tree = ast.parse(path.read_text())
    out = {}

    def params(fn):
        a = fn.args
        names = [(p.arg, "positional") for p in a.posonlyargs + a.args]
        names += [(p.arg, "keyword") for p in a.kwonlyargs]
        return names

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out[node.name] = params(node)
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    decorators = {getattr(d, "id", getattr(d, "attr", "")) for d in
                                  item.decorator_list}
                    if "property" in decorators:
                        out[f"{node.name}.{item.name}"] = "property"
                    else:
                        out[f"{node.name}.{item.name}"] = params(item)
    return out


def runtime_params(fn):
    names = []
    for p in inspect.signature(fn).parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        names.append((p.name, "keyword" if p.kind == p.KEYWORD_ONLY else "positional"))
    return names


def test_the_stubs_match_the_package():
    stubs = stub_functions()
    public = [n for n in clshade.__all__ if callable(getattr(clshade, n))
              and not isinstance(getattr(clshade, n), type)]
    for name in public:
        assert name in stubs, f"{name} has no stub"
    for cls in (clshade.Context, clshade.Scene):
        for name, member in vars(cls).items():
            if name.startswith("_") and name != "__init__":
                continue
            key = f"{cls.__name__}.{name}"
            if isinstance(member, property):
                assert stubs.get(key) == "property", key
            elif callable(member) or isinstance(member, (classmethod, staticmethod)):
                assert key in stubs, f"{key} has no stub"
    for key, params in stubs.items():
        if params == "property":
            continue
        owner, _, name = key.rpartition(".")
        fn = getattr(getattr(clshade, owner), name) if owner else getattr(clshade, name)
        want = runtime_params(fn)
        got = params
        if owner:
            static = inspect.getattr_static(getattr(clshade, owner), name)
            if isinstance(static, classmethod):
                got = params[1:]  # the runtime's is bound: no cls
            elif not isinstance(static, staticmethod):
                got, want = params[1:], want[1:]  # self
        if name == "__init__" and owner == "Scene":
            continue  # a constructor that only says which factories to use
        assert got == want, f"{key}: stub {got}, runtime {want}"
    # The exception classes and __all__ agree with the stub's classes.
    tree = ast.parse(pathlib.Path(clshade.__file__).with_name("__init__.pyi").read_text())
    classes = {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    for name in clshade.__all__:
        if isinstance(getattr(clshade, name), type):
            assert name in classes, name


def test_start_background_builder_says_false_where_no_helper_builds(ctx, monkeypatch):
    # CLSHADE_BUILDER is read at each call: "wait" and "thread" build in this process.
    for mode in ("wait", "thread"):
        monkeypatch.setenv("CLSHADE_BUILDER", mode)
        assert ctx.start_background_builder(30.0) is False


def test_the_package_carries_its_background_builder(ctx, monkeypatch):
    # The wheel installs clshade-builder beside the module and names it to the library at
    # import: the paths the library was built with are gone once a wheel is installed elsewhere.
    helper = pathlib.Path(clshade.__file__).parent / "clshade-builder"
    assert helper.is_file() and os.access(helper, os.X_OK), f"{helper} is missing"
    monkeypatch.delenv("CLSHADE_BUILDER", raising=False)
    assert clshade._core.background_builder_path() == str(helper)
    assert ctx.start_background_builder(120.0) is True
    assert ctx.start_background_builder() is True, "a second call finds it running"
