"""The two kinds of failure a user can fix, with their exit codes (0 is success, 1 a bug).

``UsageError`` (exit 2): bad usage or bad input, one line naming the problem.
``EnvironmentProblem`` (exit 3): no display, OpenGL too old, a missing library — with the fix.
Anything else escaping to the CLI is a bug (exit 1).
"""
from __future__ import annotations

EXIT_BUG = 1
EXIT_USAGE = 2
EXIT_ENVIRONMENT = 3


class SpacesimError(Exception):
    """Base of the errors the CLI turns into one line and an exit code."""

    exit_code = EXIT_BUG


class UsageError(SpacesimError, ValueError):
    """Bad usage or bad input: the message names the problem (exit 2)."""

    exit_code = EXIT_USAGE


class EnvironmentProblem(SpacesimError, RuntimeError):
    """The machine lacks something: the message says what and how to fix it (exit 3)."""

    exit_code = EXIT_ENVIRONMENT
