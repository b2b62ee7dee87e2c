"""Fixtures shared by several test folders."""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="session")
def trimesh() -> Any:
    """trimesh (the ``mesh`` extra), asked for by the tests that build meshes with it: a test
    that needs no mesh (geodesy, terrain) runs whether it is installed or not."""
    return pytest.importorskip("trimesh")
