"""The exceptions wvbi raises, each carrying wvbi's own located message.

Every error of the library is a :class:`WvbiError`. Bad input is also a :class:`ValueError`
(a configuration field, a signal argument), so ``except ValueError`` catches it as usual; a
missing file is Python's own :class:`FileNotFoundError` with wvbi's message; a wrong array
dtype or shape is a :class:`TypeError` naming the argument.
"""

from __future__ import annotations


class WvbiError(Exception):
    """Any error reported by wvbi; ``str(error)`` is the message the CLI would print."""


class ConfigError(WvbiError, ValueError):
    """A configuration file (or dict) was refused.

    Attributes:
        path: the file as given (``"<dict>"`` for a dict).
        line, column: 1-based position of the offending field in the file, or ``None``.
        field: the field path, e.g. ``"members[3].section"`` (empty for the document).
        reason: what is wrong: the value found and what was expected.
    """

    path: str
    line: int | None
    column: int | None
    field: str
    reason: str


class SignalError(WvbiError, ValueError):
    """Bad input of a signal function: a sample rate, a non-finite sample, a record too short,
    mismatched lengths or a parameter out of range (the message names which)."""


class LogError(WvbiError):
    """A run log could not be read: not MCAP, damaged, or a message that does not decode."""


class ModalError(WvbiError):
    """The modal analysis failed (a mechanism, no free DOFs, no convergence...)."""


class ExcitationError(WvbiError):
    """The wind field could not be generated (e.g. an indefinite coherence matrix)."""


class PipelineError(WvbiError):
    """A sweep could not run: a bad ``set`` override, a folder holding another plan or locked
    by another run, a file-system failure (the message says which)."""


class TableError(WvbiError):
    """A run folder's table could not be read."""


__all__ = [
    "WvbiError",
    "ConfigError",
    "SignalError",
    "LogError",
    "ModalError",
    "ExcitationError",
    "PipelineError",
    "TableError",
]
