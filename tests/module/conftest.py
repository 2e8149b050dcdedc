"""Fixtures for tests of the native module on the real GL context (Mesa llvmpipe in CI)."""
import pytest

from native_scene import vn


@pytest.fixture(scope="session")
def renderer():
    return vn.Renderer()
