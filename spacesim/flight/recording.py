"""Flight files (docs/design.md, "Flight files"): JSON Lines, recorded live and replayed bit for bit.

Line 1 is the header::

    {"format": "spacesim-flight", "version": 1, "tick_rate": 120, "camera": "quaternion",
     "start": {"position": [x, y, z], "orientation": [a, b, c, d]},
     "settings": {...SimSettings...}, "stars": ..., "view": {...}, "created": "...", "program": "..."}

``format``, ``version``, ``tick_rate``, ``camera`` and ``start`` are required; ``date`` (the clock's start,
ISO 8601 UTC as ``--date`` takes it: the flight has a date, its stars move and, within the ephemerides, the
Solar System is on; absent, the stars alone, as every flight recorded before the clock); ``settings`` (the
:class:`~spacesim.flight.simulation.SimSettings` in simulation units — rad/s, pc/s — so a replay flies exactly
like the recording; defaults when absent), ``stars`` and ``view`` (opaque to this module: the
renderer's options), ``created`` and ``program`` (strings) are optional; any other key is an error.

Then one object per input the simulation applied, with the tick it was applied in (inputs of tick
``n`` act in tick ``n``, the ``n``-th tick counted from 0); the kinds are the rows of the one table
:data:`spacesim.flight.events.EVENTS`, which parses, applies and records each of them::

    {"tick": n, "press": "pitch_up"}      {"tick": n, "release": "pitch_up"}     actions, not keys
    {"tick": n, "scroll": 1.0}            mouse-wheel notches (speed ×2 each)
    {"tick": n, "look": [dx, dy]}         mouse drag in pixels, summed over the tick
    {"tick": n, "axes": [p, y, r, s, l, t]}   gamepad axes (−1…1) from this tick on
    {"tick": n, "zoom": 1.0}              Ctrl+wheel notches (field of view ÷ 2^¼ each)
    {"tick": n, "target": 1234}           the target chosen by name or click: a star index of the field
                                          (null clears it)
    {"tick": n, "place": {"name": "Galactic Centre", "position": [x, y, z]}}
                                          a named place (pc) chosen by the search as the target
    {"tick": n, "pose": {"position": [x, y, z], "orientation": [a, b, c, d], "fov": 40.0}}
                                          a recalled bookmark ("fov" optional)

(Page Up/Down zoom and the view toggles are presses of their actions, like any key.) A kind added to
the table does not change what a version-1 file means — a file without it replays exactly as before —
so the version stays 1.

and last ``{"tick": N, "end": true}``: the flight is ``N`` ticks long (ticks 0 … N−1). Ticks never
go backwards and nothing follows the end line.

The recorder writes and flushes each line as it happens, so a crash loses nothing before the last
complete line. Reading is strict — every problem is a :class:`~spacesim.core.errors.UsageError` naming
the line — except for the two marks a crash leaves, which are tolerated with a warning in
:attr:`Flight.warnings` (the CLI prints them): a truncated last line (no newline at the end and
not valid JSON) is skipped, and a missing end line ends the flight one tick after its last event
(so that the last event still acts). Blank lines are ignored.
"""
from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from spacesim.core.errors import UsageError
from spacesim.core.vocabulary import CAMERA_MODELS as _VOCABULARY_CAMERAS
from spacesim.flight.controls import InputState, suggest
from spacesim.flight.events import EVENT_KINDS, EVENTS, finite_numbers, short
from spacesim.flight.simulation import DEFAULT_TICK_RATE, SimSettings, Simulation, tick_rate_problem
from spacesim.seed.camera import Camera, camera_for
from spacesim.seed.quaternion import Quaternion

__all__ = [
    "FORMAT",
    "VERSION",
    "Event",
    "Flight",
    "FlightHeader",
    "FlightRecorder",
    "iter_ticks",
    "make_header",
    "read_flight",
    "start_camera",
]

FORMAT = "spacesim-flight"
VERSION = 1
CAMERA_MODELS = _VOCABULARY_CAMERAS  # the names camera.camera_for accepts (a test keeps them equal)
REQUIRED_HEADER = ("format", "version", "tick_rate", "camera", "start")
OPTIONAL_HEADER = ("settings", "stars", "view", "created", "program", "date")
MAX_TICK = 10**8  # ≈ 9.6 days at 120 Hz; a replay of that many ticks runs for minutes, not hours


@dataclass(frozen=True)
class FlightHeader:
    tick_rate: int
    camera: str  # "quaternion" | "matrix"
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]  # scalar first, as written (normalised on use)
    settings: SimSettings | None = None
    stars: Any = None
    view: Any = None
    created: str | None = None
    program: str | None = None
    date: str | None = None  # ISO 8601 UTC: the clock's start (None: a flight without a date)


@dataclass(frozen=True)
class Event:
    tick: int
    kind: str  # a row of spacesim.flight.events.EVENTS
    value: Any  # as the row's parse returns it


@dataclass(frozen=True)
class Flight:
    header: FlightHeader
    events: tuple[Event, ...]
    end_tick: int  # the flight runs ticks 0 … end_tick − 1
    warnings: tuple[str, ...] = field(default=())


# -- the header ------------------------------------------------------------------------------------
def make_header(
    position: Sequence[float],
    orientation: Quaternion | Sequence[float],
    *,
    camera: str = "quaternion",
    tick_rate: int = DEFAULT_TICK_RATE,
    settings: SimSettings | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """A header dict for :class:`FlightRecorder`; ``extra`` takes the optional keys (stars, view, …)."""
    header: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "tick_rate": tick_rate,
        "camera": camera,
        "start": {"position": [float(v) for v in position], "orientation": [float(v) for v in orientation]},
        "settings": (settings or SimSettings()).to_json(),
    }
    header.update(extra)
    _parse_header(header, "header")  # never write a file that cannot be read back
    return header


def start_camera(header: FlightHeader) -> Camera:
    """The start camera the header describes — build the live camera with this too (bit-identity)."""
    q = Quaternion(*header.orientation)  # the camera normalises it once, exactly as the live camera did
    return camera_for(header.camera, header.position, q)


def _parse_header(obj: Any, where: str) -> FlightHeader:
    if not isinstance(obj, dict):
        raise UsageError(f"{where}: the header must be a JSON object, got {short(obj)}")
    if "format" not in obj:
        raise UsageError(f'{where}: missing header (the first line must be {{"format": "{FORMAT}", ...}})')
    if obj["format"] != FORMAT:
        raise UsageError(f"{where}: format must be {FORMAT!r}, got {short(obj['format'])}")
    version = obj.get("version")
    if version != VERSION or isinstance(version, bool):
        raise UsageError(f"{where}: unsupported version {short(version)} (this spacesim reads version {VERSION})")
    for key in obj:
        if key not in REQUIRED_HEADER and key not in OPTIONAL_HEADER:
            valid = (*REQUIRED_HEADER, *OPTIONAL_HEADER)
            raise UsageError(f"{where}: unknown header key {short(key)}{suggest(str(key), valid)}; "
                             f"valid: {', '.join(valid)}")
    for key in REQUIRED_HEADER:
        if key not in obj:
            raise UsageError(f"{where}: the header lacks {key!r}")
    rate = obj["tick_rate"]
    bad_rate = tick_rate_problem(rate)
    if bad_rate:
        raise UsageError(f"{where}: {bad_rate.rsplit(', got ', 1)[0]}, got {short(rate)}")
    if obj["camera"] not in CAMERA_MODELS:
        raise UsageError(f"{where}: camera must be 'quaternion' or 'matrix', got {short(obj['camera'])}")
    start = obj["start"]
    if not isinstance(start, dict) or set(start) != {"position", "orientation"}:
        raise UsageError(f'{where}: start must be {{"position": [x, y, z], "orientation": [a, b, c, d]}}, '
                         f"got {short(start)}")
    if not finite_numbers(start["position"], 3):
        raise UsageError(f"{where}: bad start pose: position must be 3 finite numbers, got "
                         f"{short(start['position'])}")
    o = start["orientation"]
    if not finite_numbers(o, 4):
        raise UsageError(f"{where}: bad start pose: orientation must be 4 finite numbers, got {short(o)}")
    if max(abs(float(x)) for x in o) == 0.0:  # any other finite quaternion normalises (Quaternion.normalized)
        raise UsageError(f"{where}: bad start pose: orientation must not be the zero quaternion, got {short(o)}")
    settings = None
    if "settings" in obj:
        if not isinstance(obj["settings"], dict):
            raise UsageError(f"{where}: settings must be a JSON object, got {short(obj['settings'])}")
        try:
            settings = SimSettings.from_json(obj["settings"])
        except (TypeError, ValueError) as e:
            raise UsageError(f"{where}: settings: {e}") from None
    for key in ("created", "program", "date"):
        if key in obj and not isinstance(obj[key], str):
            raise UsageError(f"{where}: {key} must be a string, got {short(obj[key])}")
    if "date" in obj:
        from spacesim.solar.clock import parse_date

        try:
            parse_date(obj["date"])
        except UsageError as e:
            raise UsageError(f"{where}: {e}") from None
    p, q = start["position"], o
    return FlightHeader(
        tick_rate=rate, camera=obj["camera"],
        position=(float(p[0]), float(p[1]), float(p[2])),
        orientation=(float(q[0]), float(q[1]), float(q[2]), float(q[3])),
        settings=settings, stars=obj.get("stars"), view=obj.get("view"),
        created=obj.get("created"), program=obj.get("program"), date=obj.get("date"),
    )


def _parse_event(obj: Any, where: str) -> Event | int:
    """An input event, or the end tick (an int) for the end line."""
    if not isinstance(obj, dict):
        raise UsageError(f"{where}: an event must be a JSON object, got {short(obj)}")
    if "tick" not in obj:
        raise UsageError(f"{where}: an event needs a tick, got {short(obj)}")
    tick = obj["tick"]
    if isinstance(tick, bool) or not isinstance(tick, int) or not 0 <= tick <= MAX_TICK:
        raise UsageError(f"{where}: tick must be a whole number in 0..{MAX_TICK}, got {short(tick)}")
    kinds = [k for k in obj if k != "tick"]
    unknown = [k for k in kinds if k not in EVENT_KINDS]
    if unknown:
        raise UsageError(f"{where}: unknown key {short(unknown[0])}{suggest(str(unknown[0]), EVENT_KINDS)}; "
                         f"valid: tick, {', '.join(EVENT_KINDS)}")
    if len(kinds) != 1:
        raise UsageError(f"{where}: an event needs exactly one of {', '.join(EVENT_KINDS)}, got {short(obj)}")
    kind = kinds[0]
    value = obj[kind]
    if kind == "end":
        if value is not True:
            raise UsageError(f"{where}: end must be true, got {short(value)}")
        return tick
    try:
        return Event(tick, kind, EVENTS[kind].parse(value))
    except ValueError as e:
        raise UsageError(f"{where}: {e}") from None


def _reject_constant(name: str) -> None:
    raise ValueError(f"{name} is not a number JSON allows")


def _loads(text: str) -> Any:
    return json.loads(text, parse_constant=_reject_constant)


def read_flight(path: str | os.PathLike[str]) -> Flight:
    """Read and validate a flight file; see the module docstring for what is tolerated."""
    target = Path(path)
    try:
        raw = target.read_bytes()
    except FileNotFoundError:
        raise UsageError(f"flight file {target} does not exist") from None
    except IsADirectoryError:
        raise UsageError(f"flight file {target} is a directory") from None
    except OSError as e:
        raise UsageError(f"cannot read flight file {target}: {e.strerror or e}") from None
    return parse_flight(raw, str(target))


def parse_flight(raw: bytes, source: str = "flight") -> Flight:
    """:func:`read_flight` on the bytes of a file; ``source`` names it in messages."""
    warnings: list[str] = []
    lines = raw.split(b"\n")
    complete_last = raw.endswith(b"\n")
    if complete_last:
        lines.pop()  # the empty string after the final newline
    header: FlightHeader | None = None
    events: list[Event] = []
    end: int | None = None
    last_tick = 0
    for i, line in enumerate(lines):
        n = i + 1
        where = f"{source}: line {n}"
        is_last = i == len(lines) - 1
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError:
            if is_last and not complete_last:
                warnings.append(f"{source}: line {n} is cut off (no newline, not UTF-8); skipped it")
                break
            raise UsageError(f"{where}: not UTF-8 text") from None
        if not text.strip():
            continue
        try:
            obj = _loads(text)
        except (ValueError, RecursionError) as e:
            if is_last and not complete_last:
                warnings.append(f"{source}: line {n} is cut off (no newline, not valid JSON); skipped it")
                break
            msg = e.msg if isinstance(e, json.JSONDecodeError) else str(e) or type(e).__name__
            msg = msg if len(msg) <= 80 else msg[:77] + "..."
            raise UsageError(f"{where}: not JSON ({msg})") from None
        if header is None:
            header = _parse_header(obj, where)
            continue
        if end is not None:
            raise UsageError(f"{where}: an event after the end line (tick {end})")
        ev = _parse_event(obj, where)
        tick = ev if isinstance(ev, int) else ev.tick
        if tick < last_tick:
            raise UsageError(f"{where}: ticks go backwards ({tick} after {last_tick})")
        last_tick = tick
        if isinstance(ev, int):
            end = ev
        else:
            events.append(ev)
    if header is None:
        raise UsageError(f"{source}: line 1: missing header (the file is empty)")
    if end is None:
        end = events[-1].tick + 1 if events else 0
        warnings.append(f"{source}: no end line (the recording was cut off); the flight ends at tick {end}")
    return Flight(header, tuple(events), end, tuple(warnings))


# -- recording --------------------------------------------------------------------------------------
class FlightRecorder:
    """Write a flight as it happens: the header at once, then a flushed line per input.

    ``recorder.attach(sim)`` makes it the simulation's ``on_input`` hook; :meth:`close` writes the
    end line (at ``sim.tick_count`` when attached) exactly once. A context manager too.
    """

    def __init__(self, path: str | os.PathLike[str], header_fields: Mapping[str, Any]) -> None:
        self.path = Path(path)
        header = dict(header_fields)
        _parse_header(header, "header")
        self._sim: Simulation | None = None
        self._last_tick = 0
        self.closed = False
        try:
            self._file: IO[str] = open(self.path, "w", encoding="utf-8", newline="\n")  # noqa: SIM115
        except OSError as e:
            raise UsageError(f"cannot write flight file {self.path}: {e.strerror or e}") from None
        self._write(header)

    def _write(self, obj: Mapping[str, Any]) -> None:
        try:
            self._file.write(json.dumps(obj, allow_nan=False, ensure_ascii=False) + "\n")
            self._file.flush()
        except OSError as e:
            self.closed = True
            with contextlib.suppress(OSError):
                self._file.close()
            raise UsageError(f"cannot write flight file {self.path}: {e.strerror or e}") from None

    def attach(self, sim: Simulation) -> FlightRecorder:
        self._sim = sim
        sim.on_input = self.record
        return self

    def record(self, tick: int, kind: str, value: Any) -> None:
        """One input applied in ``tick`` (the signature of ``Simulation.on_input``)."""
        if self.closed:
            return
        self._last_tick = max(self._last_tick, tick)
        self._write({"tick": tick, kind: value})

    def close(self, tick: int | None = None) -> None:
        """Write the end line and close; later calls do nothing."""
        if self.closed:
            return
        if tick is None:
            tick = self._sim.tick_count if self._sim is not None else self._last_tick + 1
        self._write({"tick": max(tick, self._last_tick), "end": True})
        self.closed = True
        self._file.close()

    def __enter__(self) -> FlightRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


# -- replay -----------------------------------------------------------------------------------------
def iter_ticks(flight: Flight, sim: Simulation,
               on_commands: Callable[[list[str]], None] | None = None) -> Iterator[int]:
    """Feed the flight's inputs into ``sim`` and run it tick by tick, yielding ``sim.tick_count``
    after each tick (render a frame whenever you like). ``sim`` must be fresh (tick 0), built from
    the header — see :meth:`spacesim.app.session.Session.replay`. The window commands a tick raised
    (the view toggles, F12, quit …) change nothing in the flight; ``on_commands`` gets them (a replay
    that draws the sky marks toggles them as the flight did)."""
    if sim.tick_count != 0:
        raise ValueError("iter_ticks needs a fresh simulation (tick 0)")
    keys = InputState()
    events = flight.events
    i = 0
    for tick in range(flight.end_tick):
        while i < len(events) and events[i].tick == tick:
            ev = events[i]
            EVENTS[ev.kind].feed(sim, keys, ev.tick, ev.kind, ev.value)
            i += 1
        sim.tick(keys)
        commands = sim.take_commands()
        if on_commands is not None and commands:
            on_commands(commands)
        yield sim.tick_count

