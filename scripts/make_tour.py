"""Generate the bundled tour flight ``assets/flights/tour.jsonl`` (spacesim replay / bare ``spacesim``).

The tour is *flown*, not written: a :class:`~spacesim.flight.simulation.Simulation` is driven tick by tick through
its ordinary inputs (the boost key and gamepad axes, exactly what a player's pad would send) and a
:class:`~spacesim.flight.recording.FlightRecorder` records them, so the file is valid by construction and
replays bit for bit. A small autopilot steers the pad: each segment gives a wanted camera path —
position p(t) and orientation B(t) — and every ``CONTROL_TICKS`` ticks the stick deflections that
take the camera there over the next control interval are set (closed loop, so small errors never
accumulate). Moves are eased (smootherstep), so the video has no jerks.

Storyline (≈ 46 s at 120 Hz):

1. at the Sun, looking at Orion, north up;
2. a slow turn to Taurus: Aldebaran, the Hyades V and the Pleiades;
3. a full 360° roll about the line of sight;
4. boost out toward the Hyades (47 pc): Aldebaran (20 pc, 2° off the track) sweeps past, nearby
   stars stream outward — the 3D parallax a flat sky chart cannot show;
5. arrive at the cluster's near edge and swing around it, looking at its centre: the cluster
   members shift against each other and against the distant background;
6. a last look back toward Orion from 40 pc out;
7. out of the galaxy and back: speed up ×2048 and pull back 31 kpc to 30 kpc above the
   galactic centre, looking back at the Sun's neighbourhood — the barred spiral around it — and come
   back exactly the way out (best replayed with the galaxy drawn:
   ``spacesim replay … --galaxy``; the bare ``spacesim`` tour draws it).

Run: ``.venv/bin/python scripts/make_tour.py [OUT]`` (default: the asset path);
``scripts/make_tour.py --galaxy-leg OUT`` writes leg 7 alone, from the Sun (``docs/video/``).
"""
from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from spacesim.flight.controls import InputState
from spacesim.flight.recording import FlightRecorder, make_header, read_flight, start_camera
from spacesim.flight.simulation import SimSettings, Simulation
from spacesim.seed.camera import look_orientation
from spacesim.seed.quaternion import Quaternion

TICK_RATE = 120
CONTROL_TICKS = 6  # the pad is updated at 20 Hz: a small file, still smooth
DT = 1.0 / TICK_RATE
SETTINGS = SimSettings(
    pitch_rate=math.radians(60.0),
    yaw_rate=math.radians(60.0),
    roll_rate=math.radians(120.0),
    speed=1.0,
    boost=10.0,
    model="direct",
    dead_zone=0.0,
)
NORTH = np.array([0.0, 0.0, 1.0])


def direction(ra_deg: float, dec_deg: float) -> np.ndarray:
    ra, dec = math.radians(ra_deg), math.radians(dec_deg)
    return np.array([math.cos(dec) * math.cos(ra), math.cos(dec) * math.sin(ra), math.sin(dec)])


HYADES = 47.0 * direction(66.75, 15.87)  # the cluster's centre (Perryman et al. 1998: 46.3 pc)
ORION = (84.0, -1.0)  # the belt, roughly
TAURUS = (64.0, 19.0)  # between the Hyades and the Pleiades


def smooth(x: float) -> float:
    """Smootherstep 0 → 1 (zero velocity and acceleration at both ends)."""
    x = min(1.0, max(0.0, x))
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0)


def look_at(position: np.ndarray, target: np.ndarray, up_hint: np.ndarray = NORTH) -> np.ndarray:
    """Orientation matrix A (rows right, up, −forward) looking from ``position`` at ``target``."""
    f = target - position
    f = f / np.linalg.norm(f)
    r = np.cross(f, up_hint)
    r = r / np.linalg.norm(r)
    u = np.cross(r, f)
    return np.array([r, u, -f])


def rotvec(m: np.ndarray) -> np.ndarray:
    """Rotation vector of the rotation matrix ``m``."""
    q = Quaternion.from_matrix(m)
    a, v = q.a, np.array([q.b, q.c, q.d])
    if a < 0:
        a, v = -a, -v
    s = float(np.linalg.norm(v))
    if s < 1e-15:
        return 2.0 * v
    return v * (2.0 * math.atan2(s, a) / s)


def between(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """Eased slerp from orientation matrix ``a`` to ``b``."""
    qa, qb = Quaternion.from_matrix(a), Quaternion.from_matrix(b)
    return qa.slerp(qb, smooth(t)).to_matrix()


Path_ = Callable[[float], tuple[np.ndarray, np.ndarray]]  # t in [0, 1] → (position, orientation matrix)


class Director:
    def __init__(self, out: Path) -> None:
        start_q = look_orientation(*ORION)
        header = make_header(
            (0.0, 0.0, 0.0), start_q, camera="quaternion", tick_rate=TICK_RATE, settings=SETTINGS,
            stars={"source": "hipparcos", "seed": 1}, view={"fov": 60.0},
            program="scripts/make_tour.py",
        )
        self.recorder = FlightRecorder(out, header)
        # the tour presses neither T nor G, so no star field is needed to fly (or replay) it
        self.sim = Simulation(start_camera(read_flight_header(header)), SETTINGS, tick_rate=TICK_RATE, sky=None)
        self.recorder.attach(self.sim)
        self.keys = InputState()
        self.axes: tuple[float, ...] = (0.0,) * 6

    @property
    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        cam = self.sim.camera
        return cam.position, cam.orientation_matrix()

    def _set_axes(self, values: tuple[float, ...]) -> None:
        values = tuple(0.0 if abs(v) < 5e-4 else round(max(-1.0, min(1.0, v)), 4) for v in values)
        if values != self.axes:
            self.axes = values
            self.sim.set_axes(*values)

    def hold(self, seconds: float) -> None:
        self._set_axes((0.0,) * 6)
        for _ in range(round(seconds * TICK_RATE)):
            self.sim.tick(self.keys)

    def press(self, action: str) -> None:
        self.keys.press(action, "tour")

    def release(self, action: str) -> None:
        self.keys.release(action, "tour")

    def follow(self, seconds: float, path: Path_) -> None:
        """Steer along ``path`` for ``seconds`` (the path's t runs 0 → 1), ending exactly on it."""
        n = round(seconds * TICK_RATE)
        s = self.sim.settings
        tick = 0
        while tick < n:
            k = min(CONTROL_TICKS, n - tick)
            want_p, want_a = path((tick + k) / n)
            p, a = self.pose
            span = k * DT
            rot = rotvec(a @ want_a.T) / span  # rad/s about the local axes (rotate(axis, +) convention)
            vel = a @ (want_p - p) / span  # pc/s in camera coordinates (x right, y up, z back)
            speed = self.sim.effective_speed
            self._set_axes((rot[0] / s.pitch_rate, rot[1] / s.yaw_rate, rot[2] / s.roll_rate,
                            vel[0] / speed, vel[1] / speed, -vel[2] / speed))
            for _ in range(k):
                self.sim.tick(self.keys)
            tick += k
        self._set_axes((0.0,) * 6)

    def close(self) -> None:
        self.recorder.close()


def read_flight_header(header: dict[str, object]):  # type: ignore[no-untyped-def]
    import json

    from spacesim.flight.recording import parse_flight

    return parse_flight((json.dumps(header) + "\n").encode()).header


def fly(out: Path) -> None:
    d = Director(out)
    d.hold(2.5)  # 1. Orion from the Sun

    p0, a0 = d.pose

    def turn(t: float) -> tuple[np.ndarray, np.ndarray]:  # 2. to Taurus
        return p0, between(a0, look_orientation(*TAURUS).to_matrix(), t)

    d.follow(5.0, turn)
    d.hold(1.0)

    def roll(t: float) -> tuple[np.ndarray, np.ndarray]:  # 3. a full roll (left)
        return p0, look_orientation(*TAURUS, roll_deg=360.0 * smooth(t)).to_matrix()

    d.follow(6.0, roll)
    d.hold(1.0)

    _, a1 = d.pose

    def aim(t: float) -> tuple[np.ndarray, np.ndarray]:
        return p0, between(a1, look_at(p0, HYADES), t)

    d.follow(1.5, aim)

    # 4. boost out toward the Hyades, to 33 pc (14 pc short of the centre)
    track = HYADES / np.linalg.norm(HYADES)
    arrive = 33.0 * track
    d.press("boost")

    def out_path(t: float) -> tuple[np.ndarray, np.ndarray]:
        p = arrive * smooth(t)
        return p, look_at(p, HYADES)

    d.follow(11.0, out_path)

    # 5. swing 80° around the cluster centre, looking at it
    rel = arrive - HYADES
    radius = float(np.linalg.norm(rel))
    axis = NORTH - track * float(NORTH @ track)
    axis /= np.linalg.norm(axis)

    def orbit(t: float) -> tuple[np.ndarray, np.ndarray]:
        phi = math.radians(80.0) * smooth(t)
        r = Quaternion.from_axis_angle(tuple(axis), phi).to_matrix()
        p = HYADES + (r.T @ rel) * (radius / np.linalg.norm(rel))
        return p, look_at(p, HYADES)

    d.follow(11.0, orbit)
    d.release("boost")
    d.hold(1.0)

    # 6. look back at Orion from out here
    p2, a2 = d.pose
    a_orion = look_at(p2, p2 + direction(*ORION))

    def back(t: float) -> tuple[np.ndarray, np.ndarray]:
        return p2, between(a2, a_orion, t)

    d.follow(4.5, back)
    d.hold(1.5)
    galaxy_leg(d)
    d.close()


def galaxy_leg(d: Director) -> None:
    """Leg 7: a pull-back out of the galaxy to 30 kpc above its centre and back (11 s).

    Turns happen standing still and the moves are straight, without turning, so the way back is the way
    out exactly reversed: the same stick deflections, negated, in reverse order. The camera returns to
    where the leg began to rounding (≈ 1e−8 pc), so the tour still ends where it ended before this leg.
    Out: looking back along the track at the Sun's neighbourhood while backing away from it (everything
    converges on it) to 30 kpc above the galactic centre, where the barred spiral fills the view with the
    Sun's place at its centre (the galactic centre 15° off it); a pause, and back. (A turn out there would
    not be undone exactly: a tick turns about its three local axes one after the other.)
    """
    from spacesim.galaxy import model as galaxy

    above = galaxy.from_galactocentric(np.array([0.0, 0.0, 30000.0]))
    up = galaxy.galactic_to_icrs(np.array([0.0, 1.0, 0.0]))  # toward l = 90°: never along the line of sight
    p3, a3 = d.pose
    back_at_sun = look_at(above, p3, up)  # forward from 30 kpc above the centre toward the Sun, = the track

    d.follow(1.0, lambda t: (p3, between(a3, back_at_sun, t)))
    d.sim.scroll(11.0)  # speed ×2048: 2 kpc/s, 20 kpc/s with the boost
    d.press("boost")
    track = float(np.linalg.norm(above - p3))
    n = round(3.5 * TICK_RATE / CONTROL_TICKS)
    record: list[tuple[float, ...]] = []
    for k in range(n):  # backing out: the forward axis negative, a smootherstep speed profile
        t0, t1 = k / n, (k + 1) / n
        dist = track * (smooth(t1) - smooth(t0))
        speed = dist / (CONTROL_TICKS * DT)
        d._set_axes((0.0, 0.0, 0.0, 0.0, 0.0, -speed / d.sim.effective_speed))
        record.append(d.axes)
        for _ in range(CONTROL_TICKS):
            d.sim.tick(d.keys)
    d._set_axes((0.0,) * 6)
    d.hold(2.0)  # 30 kpc above the centre: the barred spiral, the Sun's place at the centre of the view
    for axes in reversed(record):  # the way back: the same deflections, negated, in reverse order
        d._set_axes(tuple(-v for v in axes))
        for _ in range(CONTROL_TICKS):
            d.sim.tick(d.keys)
    d._set_axes((0.0,) * 6)
    d.release("boost")
    d.sim.scroll(-11.0)
    p4, a4 = d.pose
    import os

    if os.environ.get("TOUR_DEBUG"):
        print("leg start", p3, "end", p4, "error (pc)", np.linalg.norm(p4 - p3))
    d.follow(1.0, lambda t: (p4, between(a4, a3, t)))


def fly_galaxy_leg(out: Path) -> None:
    """Leg 7 alone, from the Sun (the README's video): ``make_tour.py --galaxy-leg OUT``."""
    d = Director(out)
    d.hold(1.0)
    galaxy_leg(d)
    d.close()


def main(argv: list[str]) -> int:
    if argv[:1] == ["--galaxy-leg"]:
        out = Path(argv[1]) if len(argv) > 1 else Path("galaxy-flight.jsonl")
        fly_galaxy_leg(out)
    else:
        out = Path(argv[0]) if argv else Path(__file__).resolve().parent.parent / "assets" / "flights" / "tour.jsonl"
        fly(out)
    flight = read_flight(out)
    print(f"{out}: {flight.end_tick} ticks ({flight.end_tick / TICK_RATE:.1f} s), {len(flight.events)} events, "
          f"{out.stat().st_size / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
