"""User directories (XDG on Linux; no extra dependency) and atomic file writing."""
from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from spacesim.core.errors import UsageError


def config_dir() -> Path:
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "spacesim"


def data_dir() -> Path:
    """Where user data lives (bookmarks): ``$XDG_DATA_HOME/spacesim``, default ``~/.local/share/spacesim``."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "spacesim"


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "spacesim"


def current_umask() -> int:
    """The process's umask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def usual_mode(path: str | os.PathLike[str], base: int = 0o666) -> None:
    """Give a ``mkstemp``/``mkdtemp`` result (0600/0700) the mode a plain ``open``/``mkdir`` would
    create: ``base`` (0o666 for files, 0o777 for directories) less the user's umask — 0644 under 022."""
    os.chmod(path, base & ~current_umask())


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "wb") -> Iterator[IO[Any]]:
    """Write to a temporary file beside ``path`` and rename it into place only on success.

    Nothing half-written is ever left behind: on any error the temporary file is removed. An
    unwritable directory or a full disk becomes a ``UsageError`` naming the path. The file gets the
    mode a plain ``open`` gives (the user's umask: 0644 under 022), not ``mkstemp``'s 0600.
    """
    target = Path(path)
    if target.exists() and not target.is_file() and not target.is_dir():
        # a device or pipe (/dev/full, /dev/stdout): write straight to it, never rename over it
        try:
            with open(target, mode) as f:
                yield f
                f.flush()
        except OSError as e:
            raise UsageError(f"cannot write {target}: {e.strerror or e}") from None
        return
    if target.is_dir():
        raise UsageError(f"cannot write {target}: it is a directory")
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise UsageError(f"cannot write {target}: directory {directory} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=directory)
    except OSError as e:
        raise UsageError(f"cannot write {target}: {e.strerror or e}") from None
    try:
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        usual_mode(tmp)
        os.replace(tmp, target)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise UsageError(f"cannot write {target}: {e.strerror or e}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
