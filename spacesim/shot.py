"""``spacesim shot OUT.png``: one headless frame (design §4).

The pose comes from ``--position`` and ``--orientation`` (a quaternion) or ``--look RA,DEC[,ROLL]``
(forward at (RA, Dec), up toward the north celestial pole) or ``--look NAME|HIP N`` (forward at that
star as seen from ``--position``; resolved by :mod:`spacesim.resolve`). ``--spin N`` applies N seeded random
±1° steps about random local axes and then the same steps undone in reverse order: the quaternion
camera comes back to where it started, the seed's literal matrix camera does not (§2.2.1, the
"gestauchte oder verzerrte Darstellung"); a matrix that has gone non-finite draws an empty sky and
the command says so on stderr (still exit 0: the picture *is* the result).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from spacesim.camera import Camera, camera_for, look_orientation
from spacesim.config import load_config
from spacesim.errors import UsageError
from spacesim.quaternion import Quaternion
from spacesim.stars import StarField, load_field

if TYPE_CHECKING:
    from spacesim.skymarks import MarkToggles

__all__ = ["SPIN_STEP_DEG", "make_camera", "run", "spin", "spin_steps"]

SPIN_STEP_DEG = 1.0


def make_camera(
    model: str,
    position: tuple[float, float, float] = (0.0, 0.0, 0.0),
    orientation: tuple[float, float, float, float] | None = None,
    look: tuple[float, float, float] | None = None,
) -> Camera:
    """The camera model ``"quaternion"`` or ``"matrix"`` at a pose given by a quaternion or a look."""
    if orientation is not None and look is not None:
        raise UsageError("give either an orientation or a look direction, not both")
    if look is not None:
        q = look_orientation(*look)
    elif orientation is not None:
        try:
            q = Quaternion(*orientation).normalized()
        except ValueError as e:
            raise UsageError(f"bad orientation {orientation}: {e}") from None
    else:
        q = Quaternion.identity()
    try:
        return camera_for(model, position, q)
    except ValueError as e:
        raise UsageError(str(e)) from None


def resolve_look(
    look: tuple[float, float, float] | str | None, field: StarField, position: tuple[float, float, float]
) -> tuple[float, float, float] | None:
    """``--look`` as (RA, Dec, roll): numbers as given; a name or ``HIP N`` through :mod:`spacesim.resolve`,
    aimed from ``position`` at the star (a bad name is exit 2 with the closest names)."""
    if look is None or not isinstance(look, str):
        return look
    from spacesim.resolve import look_at, resolver_for, star_index

    try:
        target = resolver_for(field).resolve(look)
        star = None
        if target.kind == "star" and target.hip is not None:
            i = star_index(field, target.hip)
            star = field.positions[i] if not field.at_infinity[i] else np.asarray(position) + field.positions[i]
        return look_at(target, position, star)
    except UsageError as e:
        raise UsageError(f"--look: {e}") from None


def mark_toggles(args: argparse.Namespace) -> MarkToggles:
    """The sky marks ``shot`` was asked for (``--labels --lines --names --boundaries --grid --crosshair``)."""
    from spacesim.skymarks import MarkToggles

    flags = {k: bool(getattr(args, k, False)) for k in vars(MarkToggles()) if k not in ("lines", "only")}
    lines = getattr(args, "lines", None)
    return MarkToggles(**flags, lines=lines is not None, only=constellation_ids(lines or ""))


def constellation_ids(text: str) -> frozenset[str]:
    """``Ori,cma,Ursa Major`` → {"Ori", "CMa", "UMa"} (IAU ids or names, any case); empty text → all.

    >>> sorted(constellation_ids("ori, canis major"))
    ['CMa', 'Ori']
    """
    from spacesim.constellations import load_constellations

    cons = load_constellations()
    by_key = {c.id.casefold(): c.id for c in cons.values()} | {c.name.casefold(): c.id for c in cons.values()}
    out = set()
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        if part.casefold() not in by_key:
            raise UsageError(f"--lines: unknown constellation {part!r} (give IAU ids like Ori, CMa, UMa or names)")
        out.add(by_key[part.casefold()])
    return frozenset(out)


def resolve_target(text: str | None, field: StarField) -> int | None:
    """``--target NAME|HIP N`` → the star's index in ``field`` (exit 2 with the closest names if unknown)."""
    if text is None:
        return None
    from spacesim.resolve import resolver_for, star_index

    try:
        t = resolver_for(field).resolve(text)
        if t.kind != "star" or t.hip is None:
            raise UsageError(f"{text!r} is not a star")
        return star_index(field, t.hip)
    except UsageError as e:
        raise UsageError(f"--target: {e}") from None


def spin_steps(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """N seeded steps: (axes in {0, 1, 2}, angles ±1° in radians)."""
    rng = np.random.default_rng([seed, 0x5350494E])  # "SPIN": independent of the sky's stream
    axes = rng.integers(0, 3, size=n)
    angles = np.where(rng.random(n) < 0.5, -1.0, 1.0) * math.radians(SPIN_STEP_DEG)
    return axes, angles


def spin(camera: Camera, n: int, seed: int) -> None:
    """Apply N seeded random local-axis steps, then undo them in reverse order (rotate(axis, −angle))."""
    if n <= 0:
        return
    axes, angles = spin_steps(n, seed)
    ax, an = axes.tolist(), angles.tolist()
    rotate = camera.rotate
    for a, phi in zip(ax, an, strict=True):
        rotate(a, phi)
    for a, phi in zip(reversed(ax), reversed(an), strict=True):
        rotate(a, -phi)


def run(args: argparse.Namespace) -> int:
    from spacesim.headless import HeadlessRenderer, save_png

    out = Path(args.out)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"cannot write {out}: directory {parent} does not exist")
    if out.is_dir():
        raise UsageError(f"cannot write {out}: it is a directory")
    config = load_config(getattr(args, "config", None))  # a bad config is exit 2 before any GL work
    settings = config.render_settings(args.fov)  # the same mapping fly uses; --fov wins
    seed = args.seed if args.seed is not None else config.stars.seed
    field = load_field(args.stars if args.stars is not None else config.stars.source, seed)
    look = resolve_look(args.look, field, args.position)
    camera = make_camera(args.camera, args.position, args.orientation, look)
    spin(camera, args.spin, seed)
    toggles = mark_toggles(args)
    target = resolve_target(getattr(args, "target", None), field)
    with HeadlessRenderer(tuple(args.size), settings) as renderer:
        renderer.set_stars(field)
        if toggles.any() or target is not None:
            from spacesim.catalog import star_names
            from spacesim.skymarks import SkyMarks

            names = star_names() if field.source == "hipparcos" else {}
            marks = SkyMarks(renderer.ctx, field, names)
            try:
                marks.toggles = toggles
                marks.target = target
                image = renderer.render(camera, lambda fbo: marks.draw(camera, fbo, settings.fov_deg))
            finally:
                marks.release()
        else:
            image = renderer.render(camera)
        reason = renderer.empty_reason
    if reason is not None:
        print(f"spacesim: warning: {reason} (after --spin {args.spin} on the {camera.model} camera)",
              file=sys.stderr)
    save_png(image, out)
    print(out)
    return 0
