"""Errors and exit codes: the one place where gyroctl's failure conventions live.

Every error that gyroctl raises on purpose derives from :class:`GyroctlError` and
carries the exit code that the command line returns for it:

======  ==============================================================
code    meaning
======  ==============================================================
0       success
1       a negative result: an infeasible or unverified check, a
        simulation that diverged (:class:`NegativeResult`)
2       a user error: a bad file, a bad value, an unknown key
        (:class:`UserError` and its subclasses)
3       a solver or numerical failure (:class:`NumericalFailure`)
4       an internal error: a bug in gyroctl, printed with its traceback
======  ==============================================================

A user error's message names the field and the value, so that the command line can
print it as one line on standard error without a traceback.
"""

from __future__ import annotations

import enum

__all__ = [
    "ConfigError",
    "ExitCode",
    "GyroctlError",
    "NegativeResult",
    "NumericalFailure",
    "ParameterError",
    "UserError",
]


class ExitCode(enum.IntEnum):
    """Exit codes of the ``gyroctl`` command line."""

    OK = 0
    NEGATIVE = 1
    USER_ERROR = 2
    NUMERICAL_FAILURE = 3
    INTERNAL_ERROR = 4


class GyroctlError(Exception):
    """Base class of the errors gyroctl raises on purpose."""

    exit_code: ExitCode = ExitCode.USER_ERROR


class UserError(GyroctlError, ValueError):
    """A user error: bad input that the user can correct (exit code 2)."""

    exit_code = ExitCode.USER_ERROR


class ParameterError(UserError):
    """A parameter outside its valid range.

    Parameters
    ----------
    field : str
        The name of the parameter, as the user wrote it (a config key such as
        ``gyroscope.mass`` or a Python argument name).
    value : object
        The offending value.
    reason : str
        What is wrong with it, phrased to follow "must", e.g. ``"be > 0"``.
    """

    def __init__(self, field: str, value: object, reason: str):
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{field} = {_show(value)}: must {reason}")


class ConfigError(UserError):
    """A malformed or invalid configuration file (exit code 2)."""


class NegativeResult(GyroctlError):
    """A computation that ran but whose answer is negative (exit code 1)."""

    exit_code = ExitCode.NEGATIVE


class NumericalFailure(GyroctlError, RuntimeError):
    """A solver or numerical routine that failed to produce an answer (exit code 3)."""

    exit_code = ExitCode.NUMERICAL_FAILURE


def _show(value: object) -> str:
    """Format a value for an error message: short and unambiguous."""
    text = repr(value)
    if len(text) > 80:
        text = text[:77] + "..."
    return text
