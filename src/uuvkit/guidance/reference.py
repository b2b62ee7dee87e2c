"""The reference-signal container shared by guidance, control and simulation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError, TooLongError

#: Most samples one reference holds (duration / sample time): 12 floats a sample, so a larger
#: request (a tiny speed or sample time) is refused instead of exhausting memory.
MAX_SAMPLES = 2_000_000


def check_sample_count(duration: float, sample_time: float, field: str) -> int:
    """Number of samples of a reference lasting ``duration`` s, refused above MAX_SAMPLES
    (:class:`~uuvkit.errors.TooLongError`, a ParameterError of ``field``)."""
    n = duration / sample_time
    if not n <= MAX_SAMPLES:
        raise TooLongError(f"the reference would need {n:.3g} samples (duration "
                             f"{duration:.4g} s / sample time {sample_time:.4g} s), more than "
                             f"{MAX_SAMPLES}", field=field)
    return int(np.floor(n + 1e-9)) + 1


@dataclass(frozen=True)
class Reference:
    """Desired signals sampled at the controller's instants.

    Attributes
    ----------
    t
        (N,) sample times, s, uniformly spaced from 0.
    position
        (N, 3) desired world position [x_d, y_d, z_d], m (z up).
    attitude
        (N, 3) desired Z-Y-X Euler angles [roll_d, pitch_d, yaw_d], rad; yaw continuous.
    velocity
        (N, 3) time derivative of ``position``, m/s (world frame).
    attitude_rate
        (N, 3) time derivative of ``attitude``, rad/s.
    """

    t: FloatArray
    position: FloatArray
    attitude: FloatArray
    velocity: FloatArray
    attitude_rate: FloatArray

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        for name in ("position", "attitude", "velocity", "attitude_rate"):
            if getattr(self, name).shape != (n, 3):
                raise ParameterError(f"must have shape ({n}, 3) (one row per time), got "
                                     f"{getattr(self, name).shape}", field=name)

    @property
    def dt(self) -> float:
        """Sample time, s."""
        return float(self.t[1] - self.t[0]) if self.t.shape[0] > 1 else 0.0

    @property
    def duration(self) -> float:
        """Time of the last sample, s."""
        return float(self.t[-1])

    def pose(self) -> FloatArray:
        """(N, 6) desired pose [x, y, z, roll, pitch, yaw]."""
        return np.hstack([self.position, self.attitude])

    def stacked(self) -> FloatArray:
        """(N, 12) [position, attitude, velocity, attitude_rate], the layout kernels read."""
        return np.ascontiguousarray(
            np.hstack([self.position, self.attitude, self.velocity, self.attitude_rate])
        )
