"""Exceptions that the command line turns into one-line messages and a non-zero exit."""


class PastilError(Exception):
    """Base class of every error pastil reports to its user without a traceback."""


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


class MissingDependencyError(PastilError):
    """An optional package that the output asked for needs is not installed (the message says which)."""


def one_line_warnings() -> None:
    """Show warnings as ``pastil: warning: ...`` lines, like the errors, instead of Python's two-line source excerpt.

    Called by the command line and in pastil's own worker processes, never at import (importing pastil changes
    nothing around it).
    """
    import warnings

    warnings.formatwarning = lambda message, category, filename, lineno, line=None: f"pastil: warning: {message}\n"
