"""The README's Python example, run exactly as printed."""

import re
import subprocess
import sys

import clshade
from support import bound


def readme_example(repo):
    text = (repo / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the README's Python section has one example"
    return blocks[0]


def test_the_readme_example_runs_as_printed(repo, tmp_path):
    code = readme_example(repo)
    lines = [line for line in code.splitlines() if line.strip()]
    assert len(lines) <= 10, "a ten-line example"
    run = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    shape, difference = re.search(r"\((\d+, 3)\) float32 largest difference from the "
                                  r"reference: (\S+)", run.stdout).groups()
    assert shape == str(320 * 240) + ", 3"
    # Every value is within the precise bound (docs/NUMERICS.md) of its reference value, so
    # the largest difference is within the largest bound over the image; the printed figure
    # has two significant digits, hence the 5% on top.
    scene = clshade.Scene.embedded("default")
    gb = clshade.demo_gbuffer(320, 240)
    ref = clshade.shade_reference(scene, gb["positions"], gb["normals"], gb["materials"],
                                  gb["mask"])
    assert float(difference) <= 1.05 * bound("precise", ref, scene.to_dict()).max()
    assert re.search(r"kernel seconds: \d", run.stdout)
    assert (tmp_path / "demo.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
