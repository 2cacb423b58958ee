"""Driver-time accounting for ``spacesim bench``: what of a frame is our Python and what the GL driver.

On Mesa llvmpipe a draw call is not a cheap hand-off (the vertex shader runs on the calling thread inside
``glDrawArrays``), so the Python cost of a frame is measured two ways: :func:`instrument` wraps the
renderer's vertex arrays, framebuffers and HDR texture in :class:`DriverTimer`, which adds the time spent
inside each driver call to a clock the bench subtracts; :func:`stub_draws` replaces them by
:class:`NoDraw`, whose calls do nothing, so the frame's Python runs alone. :func:`restore` puts the
originals back.
"""
from __future__ import annotations

import time
from typing import Any

__all__ = ["TIMED_ATTRS", "DriverTimer", "NoDraw", "instrument", "restore", "stub_draws"]


class DriverTimer:
    """Timing proxy for a moderngl object: each method call adds its wall time to ``clock[0]`` and its
    CPU time on this thread to ``clock[1]`` (seconds)."""

    def __init__(self, obj: Any, clock: list[float]) -> None:
        object.__setattr__(self, "_obj", obj)
        object.__setattr__(self, "_clock", clock)

    def __getattr__(self, name: str) -> Any:
        attr = getattr(self._obj, name)
        if not callable(attr):
            return attr
        clock = self._clock

        def timed(*args: Any, **kwargs: Any) -> Any:
            t, c = time.perf_counter(), time.thread_time()
            try:
                return attr(*args, **kwargs)
            finally:
                clock[1] += time.thread_time() - c
                clock[0] += time.perf_counter() - t

        object.__setattr__(self, name, timed)  # bound once: later look-ups skip __getattr__
        return timed

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self._obj, name, value)


#: The renderer's GL objects whose calls reach the driver in a frame.
TIMED_ATTRS = ("_star_vao", "_sprite_tone_vao", "_tone_vao", "_hdr_fbo", "_hdr_tex", "_feedback")


class NoDraw:
    """Stand-in for a moderngl object whose methods do nothing: the frame's Python runs, llvmpipe doesn't."""

    def __init__(self, obj: Any) -> None:
        object.__setattr__(self, "_obj", obj)

    def __getattr__(self, name: str) -> Any:
        attr = getattr(self._obj, name)
        if not callable(attr):
            return attr

        def nothing(*args: Any, **kwargs: Any) -> None:
            return None

        object.__setattr__(self, name, nothing)
        return nothing

    def __setattr__(self, name: str, value: Any) -> None:
        pass


def stub_draws(renderer: Any) -> dict[str, Any]:
    """Replace the renderer's vertex arrays, framebuffers and HDR texture by :class:`NoDraw`."""
    saved = {name: getattr(renderer, name, None) for name in TIMED_ATTRS}
    for name, obj in saved.items():
        if obj is not None:
            setattr(renderer, name, NoDraw(obj))
    return saved


def instrument(renderer: Any, clock: list[float]) -> dict[str, Any]:
    """Wrap the renderer's GL objects in :class:`DriverTimer`; returns the originals to restore."""
    saved = {name: getattr(renderer, name, None) for name in TIMED_ATTRS}
    for name, obj in saved.items():
        if obj is not None:
            setattr(renderer, name, DriverTimer(obj, clock))
    return saved


def restore(renderer: Any, saved: dict[str, Any]) -> None:
    """Put back the objects :func:`instrument` or :func:`stub_draws` replaced."""
    for name, obj in saved.items():
        setattr(renderer, name, obj)

