"""Exceptions that the command line turns into one-line messages and a non-zero exit.

A :class:`PastilError` is the user's to fix (a setting, a name, a file, the machine); any other exception is a bug
of pastil's, which the command line shows with its traceback.
"""

from __future__ import annotations

import os
from pathlib import Path


class PastilError(Exception):
    """Base class of every error pastil reports to its user without a traceback."""


class ConfigError(PastilError, ValueError):
    """A setting, a name (task, learner, variant, profile, teacher, study, ...), an option or a grid that pastil does
    not accept; the message says what was expected and what came.

    Also a :class:`ValueError`, which is what these checks raised before it existed and what Python code calling
    pastil (``except ValueError``) still catches.
    """


class DemonstrationError(PastilError, ValueError):
    """A demonstration a policy cannot be fitted to (a task's, a plugin's or one given to
    :meth:`pastil.policy.Policy.from_demonstration`): too few samples, times not increasing, another shape, or NaN
    or inf in it. A :class:`ValueError` too, as :class:`ConfigError` is."""


class UnstableSimulationError(PastilError):
    """The simulation diverged (NaN/inf state, joint speed beyond limits, sustained torque saturation).

    Parameters
    ----------
    reason : str
        What happened.
    time_s : float
        Simulated time at which it was detected.
    """

    def __init__(self, reason: str, time_s: float):
        self.reason = reason
        self.time_s = float(time_s)
        super().__init__(f"unstable simulation at t = {self.time_s:.3f} s: {reason}")


class DataFileError(PastilError):
    """An HDF5 file is partial, foreign, corrupt or of an unsupported schema version."""


class OutputExistsError(PastilError):
    """The output file exists and ``force`` was not given."""


class NoDisplayError(PastilError):
    """The GUI was asked for on a machine without a display it can open."""


class WriteError(PastilError):
    """A file could not be written: its path, the cause (``"no space left on device"``) and what is kept
    (:mod:`pastil._util.writing`, the one way pastil writes a file).

    Parameters
    ----------
    path : path
        The file that could not be written.
    cause : str
        Why, in the words of the operating system.
    kept : str
        What is kept, and where (the message's last part).
    """

    def __init__(self, path: str | os.PathLike, cause: str, kept: str):
        self.path, self.cause, self.kept = Path(path), cause, kept
        super().__init__(f"{cause} writing {self.path}; {kept}")

    def keeping(self, more: str) -> WriteError:
        """The same failure with ``more`` said about what is kept (a caller knows what else its work left)."""
        return WriteError(self.path, self.cause, f"{self.kept}; {more}")


class MissingDependencyError(PastilError):
    """An optional package that the output asked for needs is not installed (the message says which)."""


def one_line_warnings() -> None:
    """Show warnings as ``pastil: warning: ...`` lines, like the errors, instead of Python's two-line source excerpt.

    Called by the command line and in pastil's own worker processes, never at import (importing pastil changes
    nothing around it).
    """
    import warnings

    warnings.formatwarning = lambda message, category, filename, lineno, line=None: f"pastil: warning: {message}\n"
