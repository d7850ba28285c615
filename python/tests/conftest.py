"""Fixtures of the clshade Python tests.

The program caches default to directories inside the build tree, so a run is hermetic and a
second run loads its programs instead of compiling them (scripts/python-test.sh sets them too).
Importing clshade here, not inside the tests, makes a missing or broken module fail the whole
run at collection.
"""

import os
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[2]
for var, sub in (("POCL_CACHE_DIR", "pocl-cache"), ("CLSHADE_CACHE_DIR", "clshade-cache")):
    if var not in os.environ:
        os.environ[var] = str(REPO / "build" / "python-test" / sub)
        os.makedirs(os.environ[var], exist_ok=True)

import clshade  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(scope="session")
def ctx():
    return clshade.Context()


@pytest.fixture(scope="session")
def repo():
    return REPO
