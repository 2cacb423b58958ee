"""spacesim: a free-flight quaternion camera over the real sky (a port of Hofmann's SpaceSim, 2009)."""
from __future__ import annotations

__version__ = "0.1.0"
