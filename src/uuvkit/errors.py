"""User-facing error types.

Every problem a user can cause (a bad file, a bad option, an infeasible request) raises a
subclass of :class:`UuvkitError`. The CLI turns each into one line on stderr::

    scenes/reef.toml: obstacles[2].radius: must be > 0, got -1.0

and exits with code 2. Any other exception is a bug in uuvkit.
"""

from __future__ import annotations

import re
from typing import Any

#: Control characters (a newline in a TOML key, say) are shown escaped: the message stays one line.
_CONTROL = re.compile("[\x00-\x1f\x7f]")
#: Longest problem text shown (a value echoed back from a huge file is cut, not printed whole).
MAX_PROBLEM_CHARS = 2000


class UuvkitError(Exception):
    """Base of all user-facing uuvkit errors.

    Parameters
    ----------
    problem
        What is wrong, in words.
    source
        The file (or "option --x", or "argument") the problem came from, if any.
    field
        The field inside the source, dotted with list indices (``obstacles[2].radius``).
    """

    def __init__(self, problem: str, *, source: str | None = None, field: str | None = None):
        self.problem = problem
        self.source = source
        self.field = field
        super().__init__(self.message)

    @property
    def message(self) -> str:
        """One line: ``source: field: problem`` with the missing parts left out."""
        problem = self.problem
        if problem and len(problem) > MAX_PROBLEM_CHARS:
            problem = problem[: MAX_PROBLEM_CHARS - 5] + " ..."
        parts = [p for p in (self.source, self.field, problem) if p]
        return _CONTROL.sub(lambda m: repr(m.group())[1:-1], ": ".join(parts))

    def __str__(self) -> str:
        return self.message

    def with_source(self, source: str) -> UuvkitError:
        """Return the same error, naming ``source`` where none was named yet."""
        if self.source is None:
            self.source = source
            self.args = (self.message,)
        return self

    def with_prefix(self, prefix: str) -> UuvkitError:
        """Return the same error with ``prefix`` put in front of its field (``vehicle.mass``)."""
        self.field = f"{prefix}.{self.field}" if self.field else prefix
        self.args = (self.message,)
        return self


class InvalidInputError(UuvkitError, ValueError):
    """A file, parameter or option that is malformed or out of range."""


class SceneError(InvalidInputError):
    """An invalid scene (obstacles, start, goal, bounds)."""


class VehicleError(InvalidInputError):
    """Invalid vehicle parameters."""


class ParameterError(InvalidInputError):
    """Invalid algorithm, controller or experiment parameters, or CLI options."""


class TooLongError(ParameterError):
    """A reference or flight that would need more samples than the closed loop runs
    (:data:`uuvkit.guidance.reference.MAX_SAMPLES`): a path too long for its speed and sample
    time. Its ``field`` names the setting that makes it so."""


class UnknownKindError(InvalidInputError):
    """A kind no registry knows (of solid, controller or allocator): the message lists the
    known ones (:class:`uuvkit.registry.Registry`)."""


class InfeasibleError(UuvkitError):
    """A well-formed request that cannot be met (start inside an obstacle, a zero budget)."""


class NumericalError(UuvkitError, ArithmeticError):
    """A computation that failed numerically (a diverging simulation, a NaN cost)."""


class SimulationDiverged(NumericalError):
    """A closed-loop or open-loop run left its sane envelope or produced NaN/inf.

    Attributes
    ----------
    time
        When it happened, s (``nan`` if unknown).
    state
        The offending (12,) state, or None.
    """

    def __init__(self, problem: str, *, time: float = float("nan"), state: Any = None,
                 source: str | None = None, field: str | None = None):
        super().__init__(problem, source=source, field=field)
        self.time = float(time)
        self.state = state


class ResultsConflictError(UuvkitError):
    """An output folder that holds results of a different experiment or parameter set."""
