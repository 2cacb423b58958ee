"""Shared fixtures: one EGL context for the session and a GL-error check around every GL test."""
from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

# CI replays the same examples every run (a red CI must be reproducible); locally hypothesis explores.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev"))

GOLDEN_DIR = Path(__file__).parent / "golden"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--regen-golden",
        action="store_true",
        default=False,
        help="rewrite the reference images in tests/golden/ from the current renderer",
    )


@pytest.fixture(scope="session")
def regen_golden(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--regen-golden")) or os.environ.get("SPACESIM_REGEN_GOLDEN") == "1"


@pytest.fixture(scope="session")
def gl_ctx() -> Iterator[object]:
    """One standalone EGL context (Mesa llvmpipe here) shared by every GL test."""
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as e:  # pragma: no cover - depends on the machine
        pytest.skip(f"no EGL OpenGL 3.3 context (install libegl1 and libgl1-mesa-dri): {e}")
    yield ctx
    ctx.release()


@pytest.fixture()
def ctx(gl_ctx: object) -> Iterator[object]:
    """The session context, made current (other tests create and drop contexts of their own), with
    ``ctx.error == "GL_NO_ERROR"`` asserted before and after the test."""
    with gl_ctx:  # type: ignore[attr-defined]
        err = gl_ctx.error  # type: ignore[attr-defined]
        assert err == "GL_NO_ERROR", f"GL error left by an earlier test: {err}"
        yield gl_ctx
        err = gl_ctx.error  # type: ignore[attr-defined]
        assert err == "GL_NO_ERROR", f"GL error raised during the test: {err}"
