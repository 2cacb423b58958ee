"""The ``spacesim`` command (design §4): argparse subcommands that parse, then dispatch.

Each subcommand's work lives in its own module and is imported only when that command runs, so
``spacesim drift`` never loads OpenGL and ``spacesim --help`` is instant. Errors the user can fix
become one line on stderr and exit code 2 (bad input) or 3 (environment); see ``errors.py``.
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from spacesim import __version__
from spacesim.errors import EXIT_BUG, EXIT_ENVIRONMENT, EXIT_USAGE, SpacesimError
from spacesim.vocabulary import CAMERA_MODELS, STAR_SOURCES

MAX_SIZE = 16384  # the renderer re-checks against GL_MAX_TEXTURE_SIZE / viewport dims
MAX_POSITION_PC = 1e12  # ±1e12 pc: far beyond the observable universe (1.4e10 pc), far inside float32
MIN_FOV_DEG = 1e-3  # below this the projection's 1/tan(fov/2) leaves float32's range
MAX_SPIN = 1_000_000  # --spin steps: bounded time (~30 s) and memory (~60 MB)
MAX_DRIFT_STEPS = 100_000_000  # drift holds the step sequence in memory: ~16 bytes a step


def one_line(message: str) -> str:
    r"""A message made fit for one line of stderr: control characters (a newline in a file name or a
    value) are shown escaped.

    >>> one_line("bad value '1\n2'\r")
    "bad value '1\\n2'\\r"
    """
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (design §4), not usage text plus a message."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)}\n")

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # argparse drops a lone "--" before converting, so `--size=--` would reach the command as []
        if action.option_strings and action.nargs is None and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, got '--'")
        return super()._get_values(action, arg_strings)


# -- value parsers (each raises ArgumentTypeError with a message naming the value) -------------
def _floats(text: str, n_min: int, n_max: int, what: str) -> tuple[float, ...]:
    parts = [p.strip() for p in text.split(",")]
    if not n_min <= len(parts) <= n_max:
        count = str(n_min) if n_min == n_max else f"{n_min} or {n_max}"
        raise argparse.ArgumentTypeError(f"{what} needs {count} comma-separated numbers, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} must be numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"{what} must be finite numbers, got {text!r}")
    return values


def parse_size(text: str) -> tuple[int, int]:
    """``WxH`` → (W, H), both 1 … 16384.

    >>> parse_size("320x200")
    (320, 200)
    """
    w, sep, h = text.lower().partition("x")
    if not sep or not w.strip().isdigit() or not h.strip().isdigit():
        raise argparse.ArgumentTypeError(f"size must look like WIDTHxHEIGHT (e.g. 1280x720), got {text!r}")
    width, height = int(w), int(h)
    if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise argparse.ArgumentTypeError(f"size must be 1..{MAX_SIZE} in each direction, got {text!r}")
    return width, height


def parse_position(text: str) -> tuple[float, float, float]:
    x, y, z = _floats(text, 3, 3, "position")
    if max(abs(x), abs(y), abs(z)) > MAX_POSITION_PC:
        raise argparse.ArgumentTypeError(f"position must be within ±{MAX_POSITION_PC:g} pc, got {text!r}")
    return (x, y, z)


def parse_orientation(text: str) -> tuple[float, float, float, float]:
    q = _floats(text, 4, 4, "orientation")
    if all(v == 0.0 for v in q):
        raise argparse.ArgumentTypeError("orientation must not be the zero quaternion")
    big = max(abs(v) for v in q)  # prescale: 1e308,1e308,0,0 and 1e-320,0,0,0 are valid rotations too
    a, b, c, d = (v / big for v in q)
    return (a, b, c, d)


def parse_look(text: str) -> tuple[float, float, float]:
    v = _floats(text, 2, 3, "look (RA,DEC[,ROLL] in degrees)")
    ra, dec = v[0], v[1]
    roll = v[2] if len(v) == 3 else 0.0
    if not -90.0 <= dec <= 90.0:
        raise argparse.ArgumentTypeError(f"declination must be within -90..90 degrees, got {dec:g}")
    return (ra, dec, roll)


def parse_fov(text: str) -> float:
    try:
        fov = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"fov must be a number of degrees, got {text!r}") from None
    if not (math.isfinite(fov) and MIN_FOV_DEG <= fov < 180.0):
        raise argparse.ArgumentTypeError(
            f"fov must be at least {MIN_FOV_DEG:g} and below 180 degrees, got {text!r}")
    return fov


def _nonneg_int(what: str, maximum: int | None = None) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            shown = text if len(text) <= 40 else text[:37] + "..."
            raise argparse.ArgumentTypeError(f"{what} must be a whole number, got {shown!r}") from None
        if v < 0:
            raise argparse.ArgumentTypeError(f"{what} must not be negative, got {text.strip()[:40]}")
        if maximum is not None and v > maximum:
            raise argparse.ArgumentTypeError(f"{what} must be at most {maximum:,}, got {text.strip()[:40]}")
        return v

    parse.__name__ = what
    return parse


def _positive_int(what: str, maximum: int | None = None) -> Callable[[str], int]:
    inner = _nonneg_int(what, maximum)

    def parse(text: str) -> int:
        v = inner(text)
        if v == 0:
            raise argparse.ArgumentTypeError(f"{what} must be at least 1, got 0")
        return v

    parse.__name__ = what
    return parse


# -- the parser --------------------------------------------------------------------------------
def _add_view_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--stars", choices=STAR_SOURCES, default=None,
                   help="star source (default: hipparcos, procedural when the catalog is missing)")
    p.add_argument("--camera", choices=CAMERA_MODELS, default="quaternion", help="camera model")
    p.add_argument("--seed", type=_nonneg_int("seed"), default=None,
                   help="seed of the procedural sky (and of --spin): default the config's [stars] seed, 1")
    p.add_argument("--fov", type=parse_fov, default=None, help="vertical field of view in degrees (60)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="spacesim", description=__doc__.split("\n")[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"spacesim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    fly = sub.add_parser("fly", help="the interactive demo (needs a display)")
    _add_view_options(fly)
    fly.add_argument("--size", type=parse_size, default=None, help="window size WxH (1280x720)")
    fly.add_argument("--fullscreen", action="store_true", help="start in fullscreen")
    fly.add_argument("--record", metavar="FILE", default=None, help="record the flight to FILE (JSON Lines)")
    fly.add_argument("--config", metavar="FILE", default=None, help="config TOML (default: user config dir)")
    # -- issue 14 (minimal; issue 13 brings the full set): hold a given view, e.g. for the peer benchmark
    fly.add_argument("--position", type=parse_position, default=None, metavar="X,Y,Z",
                     help="start position in parsecs (ICRS, Sun at the origin)")
    fly.add_argument("--look", type=parse_look, default=None, metavar="RA,DEC[,ROLL]",
                     help="start looking at (RA, Dec) in degrees, up toward the north pole")
    # -- end issue 14
    fly.set_defaults(handler="spacesim.app:fly")

    shot = sub.add_parser("shot", help="render one frame headlessly to a PNG")
    shot.add_argument("out", metavar="OUT.png", help="the PNG to write")
    _add_view_options(shot)
    shot.add_argument("--size", type=parse_size, default=(640, 400), help="image size WxH (640x400)")
    shot.add_argument("--position", type=parse_position, default=(0.0, 0.0, 0.0), metavar="X,Y,Z",
                      help="camera position in parsecs (ICRS, Sun at the origin)")
    orient = shot.add_mutually_exclusive_group()
    orient.add_argument("--orientation", type=parse_orientation, default=None, metavar="A,B,C,D",
                        help="camera quaternion, scalar first (normalised)")
    orient.add_argument("--look", type=parse_look, default=None, metavar="RA,DEC[,ROLL]",
                        help="point forward at (RA, Dec) in degrees, up toward the north pole")
    shot.add_argument("--spin", type=_nonneg_int("spin", MAX_SPIN), default=0, metavar="N",
                      help="apply N seeded random 1-degree steps, then undo them in reverse order")
    shot.add_argument("--config", metavar="FILE", default=None, help="config TOML for star options")
    shot.set_defaults(handler="spacesim.shot:run")

    replay = sub.add_parser("replay", help="replay a recorded flight headlessly (video or PNGs)")
    replay.add_argument("flight", metavar="FLIGHT", help="a flight file (JSON Lines)")
    replay.add_argument("--out", metavar="FILE.mp4|DIR", default=None,
                        help="an .mp4 video or a directory for a PNG sequence (default: final pose only)")
    replay.add_argument("--size", type=parse_size, default=(640, 360), help="frame size WxH (640x360)")
    replay.add_argument("--fps", type=_positive_int("fps"), default=30, help="frames per second (30)")
    replay.set_defaults(handler="spacesim.replay:run")

    bench = sub.add_parser("bench", help="performance figures (design §6)")
    bench.add_argument("--json", action="store_true", help="machine-readable output")
    bench.add_argument("--quick", action="store_true", help="fewer frames and star counts (a smoke run)")
    bench.set_defaults(handler="spacesim.bench:run")

    drift = sub.add_parser("drift", help="matrix vs quaternion orthonormality study (seed §2.2.1)")
    drift.add_argument("--steps", type=_positive_int("steps", MAX_DRIFT_STEPS), default=1_000_000,
                       help="steps (1000000, at most 100000000)")
    drift.add_argument("--seed", type=_nonneg_int("seed"), default=0, help="seed of the step sequence")
    drift.add_argument("--plot", metavar="FILE.png", default=None, help="write a log-log plot")
    drift.add_argument("--json", action="store_true", help="machine-readable output")
    drift.set_defaults(handler="spacesim.drift:run")
    return parser


def _dispatch(target: str, args: argparse.Namespace) -> int:
    module_name, _, func_name = target.partition(":")
    func = getattr(importlib.import_module(module_name), func_name)
    result = func(args)
    return 0 if result is None else int(result)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    target = getattr(args, "handler", None) or "spacesim.app:default"
    try:
        return _dispatch(target, args)
    except SpacesimError as e:
        print(f"spacesim: error: {one_line(str(e))}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("spacesim: interrupted", file=sys.stderr)
        return 130
    except MemoryError as e:  # the machine, not the input: say so in one line (design §4 exit 3)
        detail = one_line(str(e))[:160] or "MemoryError"
        print(f"spacesim: error: out of memory ({detail}) — ask for less (a smaller --size, fewer steps)",
              file=sys.stderr)
        return EXIT_ENVIRONMENT
    except BrokenPipeError:
        return EXIT_BUG


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
