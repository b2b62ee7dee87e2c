"""Controller parameters (eq. 47): frozen dataclasses, the optimiser's vector, JSON mappings.

Three families, each a frozen dataclass validated when built:

- :class:`PIDParams`: six channels x (kp, ki, kd), 18 numbers (parallel PID of Moezi et al. 2016).
- :class:`T1Params`: the 29 variables of the type-1 fuzzy controller (eq. 47).
- :class:`IT2Params`: the 31 variables of the interval type-2 fuzzy controller (eq. 47).

Each has ``to_vector()`` / ``from_vector(v)`` (the reals Nelder-Mead moves; every vector maps to
parameters that satisfy eq. 47, see :mod:`uuvkit.control.reparam`), ``to_mapping()`` /
``from_mapping(d)`` (named values for JSON), ``hand_tuned()`` (the documented starting point of
the tuning) and ``packed()`` with ``kind_code`` (the flat array the compiled kernels read, see
:mod:`uuvkit.control.layout`).

Units. Channel c's error is in m (surge, sway, heave: body-frame position error o_T, eq. 33) or
rad (roll, pitch, yaw: axis-angle attitude error o_R, eq. 34); its rate in m/s or rad/s. A
channel's output is the body-frame generalised force tau_c: a force in N (surge, sway, heave)
or a moment in N m (roll, pitch, yaw). The allocation (eq. 37-38 with unit channel gains,
:mod:`uuvkit.vehicle.allocation`) turns tau into thrusts that produce exactly that wrench when
it is within the thrusters' limits.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeVar, runtime_checkable

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.control import layout
from uuvkit.control.reparam import (
    above_one_from_free,
    free_from_above_one,
    free_from_non_negative,
    free_from_ordered,
    free_from_positive,
    free_vector,
    non_negative_from_free,
    ordered_from_free,
    positive_from_free,
)
from uuvkit.errors import ParameterError, UuvkitError

if TYPE_CHECKING:
    from uuvkit.vehicle.model import VehicleModel


#: The six control channels, in the order of errors, rates and outputs.
CHANNELS: tuple[str, ...] = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: Natural frequency of the hand-tuned translation channels, rad/s.
POLE_TRANSLATION = 1.5
#: Natural frequency of the hand-tuned rotation channels, rad/s.
POLE_ROTATION = 2.0
#: Error (m, m, m, rad, rad, rad) at which a hand-tuned kp may ask for an axis's whole thrust
#: range: the amplitudes of the tuning reference (guidance.TuningReferenceSpec's defaults).
FULL_THRUST_ERROR = (0.3, 0.3, 0.3, 0.15, 0.15, 0.15)
#: Slope of the hand-tuned type-1 surface at the origin, du/do = du/do' (its rule base, below).
T1_ORIGIN_SLOPE = 0.3076


def _axis_mass_damping_reach(model: VehicleModel | None) -> tuple[FloatArray, FloatArray,
                                                                 FloatArray]:
    """(6,) diagonal of M_RB + M_A (kg, kg m^2), (6,) linear damping of the vehicle and (6,)
    the largest |tau| each axis reaches both ways within the thrust limits (0: axis off)."""
    if model is None:
        from uuvkit.vehicle import preset

        model = preset()
    limits = model.axis_limits()
    return (np.diag(model.mass_matrix).copy(),
            np.array(model.params.linear_damping, dtype=np.float64),
            np.minimum(-limits[:, 0], limits[:, 1]))


def hand_tuned_poles(mass: FloatArray, reach: FloatArray) -> FloatArray:
    """(6,) natural frequency of each axis's hand-tuned loop, rad/s.

    :data:`POLE_TRANSLATION` or :data:`POLE_ROTATION`, lowered where the thrusters are weak so
    that kp = M w^2 asks for at most the axis's thrust range ``reach`` (N, N m) at the error
    :data:`FULL_THRUST_ERROR`: w = min(w_0, sqrt(reach / (M e))). An axis that is off
    (reach 0) keeps w_0: its channel has no effect. No preset is limited (docs/controllers.md).
    """
    omega = np.array([POLE_TRANSLATION] * 3 + [POLE_ROTATION] * 3)
    error = np.asarray(FULL_THRUST_ERROR)
    with np.errstate(divide="ignore", invalid="ignore"):
        limited = np.sqrt(reach / (mass * error))
    return np.where(reach > 0.0, np.minimum(omega, limited), omega)


def _number(value: Any, name: str) -> float:
    """``value`` as a finite float, or a ParameterError naming ``name``."""
    return validation.real(value, name, ParameterError)


def _positive(value: Any, name: str) -> float:
    return validation.real(value, name, ParameterError, low=0.0, low_open=True)


def _check_keys(data: Any, expected: tuple[str, ...]) -> Mapping[str, Any]:
    """``data`` as a mapping with exactly the keys ``expected``."""
    return validation.check_keys(data, expected, error=ParameterError, what="the parameters")


def _set_floats(obj: object, names: tuple[str, ...], check: Any) -> None:
    """Validate and normalise float fields of a frozen dataclass in ``__post_init__``."""
    for name in names:
        object.__setattr__(obj, name, check(getattr(obj, name), name))


# --------------------------------------------------------------------------------------------
# Per-channel gain triples (shared by PID and fuzzy controllers)
# --------------------------------------------------------------------------------------------

GainsT = TypeVar("GainsT", bound="_PositiveGains")


@dataclass(frozen=True, kw_only=True)
class _PositiveGains:
    """Three positive numbers of one channel; subclasses name them."""

    def __post_init__(self) -> None:
        _set_floats(self, self.names(), _positive)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def values(self) -> tuple[float, ...]:
        return tuple(getattr(self, name) for name in self.names())

    @classmethod
    def from_mapping(cls: type[GainsT], data: Any) -> GainsT:
        data = _check_keys(data, cls.names())
        return cls(**{name: data[name] for name in cls.names()})

    def to_mapping(self) -> dict[str, float]:
        return dict(zip(self.names(), self.values(), strict=True))


@dataclass(frozen=True, kw_only=True)
class PIDGains(_PositiveGains):
    """Gains of one PID channel: u = kp e + ki int(e) dt + kd e' (all > 0).

    Attributes
    ----------
    kp
        Proportional gain, N/m or N m/rad.
    ki
        Integral gain, N/(m s) or N m/(rad s).
    kd
        Derivative gain, N s/m or N m s/rad.
    """

    kp: float
    ki: float
    kd: float


@dataclass(frozen=True, kw_only=True)
class FuzzyScaling(_PositiveGains):
    """Scaling of one fuzzy channel (Figure 10): inputs into [-1, 1], the output back out.

    Attributes
    ----------
    input_gain
        Error scaling, 1/m or 1/rad: the normalised error is clip(input_gain * e, -1, 1).
    rate_gain
        Rate scaling, s/m or s/rad: the normalised rate is clip(rate_gain * e', -1, 1).
    output_gain
        Output scaling, N or N m: tau = output_gain * fuzzy output (in [-1, 1]).
    """

    input_gain: float
    rate_gain: float
    output_gain: float


def _check_channels(obj: object, kind: type[_PositiveGains]) -> None:
    for channel in CHANNELS:
        if not isinstance(getattr(obj, channel), kind):
            raise ParameterError(f"must be a {kind.__name__}", field=channel)


def _channels_free(obj: object) -> list[float]:
    """Log of every channel gain, channel by channel (18 values)."""
    out: list[float] = []
    for channel in CHANNELS:
        gains: _PositiveGains = getattr(obj, channel)
        out.extend(free_from_positive(v, f"{channel}.{n}")
                   for n, v in zip(gains.names(), gains.values(), strict=True))
    return out


def _channels_from_free(kind: type[GainsT], x: FloatArray) -> dict[str, GainsT]:
    """Inverse of :func:`_channels_free`: (18,) free reals -> one gain triple per channel."""
    triples = x.reshape(len(CHANNELS), 3)
    return {channel: kind(**{name: positive_from_free(float(v))
                             for name, v in zip(kind.names(), row, strict=True)})
            for channel, row in zip(CHANNELS, triples, strict=True)}


def _channels_from_mapping(kind: type[GainsT], data: Mapping[str, Any]) -> dict[str, GainsT]:
    out = {}
    for channel in CHANNELS:
        try:
            out[channel] = kind.from_mapping(data[channel])
        except UuvkitError as error:
            raise error.with_prefix(channel) from None
    return out


def _channel_array(obj: object) -> FloatArray:
    """(6, 3) gains, one row per channel."""
    return np.array([getattr(obj, channel).values() for channel in CHANNELS])


# --------------------------------------------------------------------------------------------
# PID
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class PIDParams:
    """Six parallel PID channels (18 numbers): tau_c = kp e_c + ki int(e_c) dt + kd d_c.

    The derivative is the two-degree-of-freedom form of Astrom & Murray (*Feedback Systems*,
    sec. 10.5, setpoint weighting): d_c = c r_c' - y_c', low-pass filtered with the standard
    time constant T_f = T_d / N, T_d = kd / kp, N = :attr:`DERIVATIVE_FILTER_N`, by the closed
    loop. -y_c' is the rate of channel c's error with the reference held still (``-nu - omega x
    o_T`` and ``-J_l^-1(o_R) omega``, eq. 33-35) and c r_c' the reference's share of the error
    rate (the planned velocity, analytic and smooth):

    - ``derivative_weight`` c = 0 (the default): the derivative acts on the measurement only, no
      derivative kick when the reference starts, jumps or turns; tracking a reference moving
      at speed v it lags by about (D + kd) v / kp.
    - c = 1: the derivative acts on the whole error rate (the velocity error of trajectory
      tracking); the lag falls to about D v / kp, at the price of a kick of kd v when the
      reference starts moving. The shipped BlueROV2 PID uses it (docs/controllers.md).

    Vector form (18 reals): ``log`` of (kp, ki, kd) for surge, sway, heave, roll, pitch, yaw;
    c is a fixed setting, not tuned (:meth:`with_vector` keeps it).
    """

    surge: PIDGains
    sway: PIDGains
    heave: PIDGains
    roll: PIDGains
    pitch: PIDGains
    yaw: PIDGains
    derivative_weight: float = 0.0

    kind: ClassVar[str] = "pid"
    kind_code: ClassVar[int] = layout.KIND_PID
    size: ClassVar[int] = 18
    #: N of the derivative filter T_f = kd / (N kp) (dimensionless; 10 is the textbook value).
    DERIVATIVE_FILTER_N: ClassVar[float] = 10.0

    def __post_init__(self) -> None:
        _check_channels(self, PIDGains)
        weight = validation.real(self.derivative_weight, "derivative_weight", ParameterError,
                                 low=0.0, high=1.0)
        object.__setattr__(self, "derivative_weight", weight)

    @classmethod
    def hand_tuned(cls, model: VehicleModel | None = None) -> PIDParams:
        """The documented start of the tuning, derived from the vehicle (docs/controllers.md).

        Each axis as a decoupled mass-damper M s^2 + (D + kd) s + kp with M the diagonal of
        M_RB + M_A (kg, kg m^2) and D the linear damping (N s/m, N m s/rad), placed at natural
        frequency w = :data:`POLE_TRANSLATION` (surge, sway, heave) or :data:`POLE_ROTATION`
        rad/s with damping ratio 1: kp = M w^2, kd = max(2 M w - D, M w / 10), and a slow
        integral ki = kp w / 10 that removes steady offsets (mUUV-WJ-1 is 0.29 N heavy). The
        outputs are the generalised force in N and N m.

        Parameters
        ----------
        model
            The vehicle (default: the mUUV-WJ-1 preset).
        """
        mass, damping, reach = _axis_mass_damping_reach(model)
        omega = hand_tuned_poles(mass, reach)
        kp = mass * omega**2
        kd = np.maximum(2.0 * mass * omega - damping, 0.1 * mass * omega)
        ki = kp * omega / 10.0
        return cls._of({channel: PIDGains(kp=float(kp[c]), ki=float(ki[c]), kd=float(kd[c]))
                        for c, channel in enumerate(CHANNELS)})

    @classmethod
    def _of(cls, gains: Mapping[str, PIDGains], derivative_weight: Any = 0.0) -> PIDParams:
        """The parameters of the six channels' gains (keyed by :data:`CHANNELS`)."""
        return cls(surge=gains["surge"], sway=gains["sway"], heave=gains["heave"],
                   roll=gains["roll"], pitch=gains["pitch"], yaw=gains["yaw"],
                   derivative_weight=derivative_weight)

    def gains(self) -> FloatArray:
        """(6, 3) array of [kp, ki, kd] per channel."""
        return _channel_array(self)

    def to_vector(self) -> FloatArray:
        """(18,) free reals for the optimiser."""
        return np.array(_channels_free(self))

    @classmethod
    def from_vector(cls, vector: object) -> PIDParams:
        """Parameters of any (18,) real vector (inverse of :meth:`to_vector`)."""
        x = free_vector(vector, cls.size, cls.__name__)
        return cls._of(_channels_from_free(PIDGains, x))

    def with_vector(self, vector: object) -> PIDParams:
        """These parameters with the free reals of ``vector`` (the fixed settings kept)."""
        return replace(type(self).from_vector(vector), derivative_weight=self.derivative_weight)

    def to_mapping(self) -> dict[str, Any]:
        """Named values: ``{"surge": {"kp": ..., "ki": ..., "kd": ...}, ...,
        "derivative_weight": c}``."""
        return {**{channel: getattr(self, channel).to_mapping() for channel in CHANNELS},
                "derivative_weight": self.derivative_weight}

    @classmethod
    def from_mapping(cls, data: Any) -> PIDParams:
        """Inverse of :meth:`to_mapping`; every channel required (``derivative_weight``
        optional, default 0), no other key accepted."""
        data = validation.check_keys(data, CHANNELS, ("derivative_weight",),
                                     error=ParameterError, what="the parameters")
        weight = data.pop("derivative_weight", 0.0)
        return cls._of(_channels_from_mapping(PIDGains, data), weight)

    def packed(self) -> FloatArray:
        """(PID_SIZE,) array for the kernels: kp of the six channels, then ki, kd, T_f (s)
        and c."""
        gains = self.gains()
        filter_time = gains[:, 2] / (self.DERIVATIVE_FILTER_N * gains[:, 0])
        return np.ascontiguousarray(np.concatenate([gains.T.reshape(-1), filter_time,
                                                    [self.derivative_weight]]))

    def derivative_filter_time(self) -> FloatArray:
        """(6,) T_f = kd / (N kp) of each channel, s."""
        return self.packed()[layout.PID_TF:layout.PID_SIZE].copy()


# --------------------------------------------------------------------------------------------
# Type-1 fuzzy
# --------------------------------------------------------------------------------------------

_T1_SHAPE = ("width_0", "width_1", "width_2", "slope")
_T1_KEYS = (*_T1_SHAPE, "centre_1", "centre_2", "consequents", *CHANNELS)


@dataclass(frozen=True, kw_only=True)
class T1Params:
    """The 29 variables of the type-1 fuzzy controller (eq. 40-42, 47).

    Both inputs (normalised error and rate) share the membership functions (a_i = c_i,
    b_i = d_i) and all six channels share them and the consequents; only the scalings differ.

    Attributes
    ----------
    width_0, width_1, width_2
        a_0, a_1, a_2 > 0: Gaussian MFs exp(-a_i (o - b_i)^2) at b_0 = 0 and +-b_1, +-b_2
        (a_-i = a_i), in 1/(normalised unit)^2.
    slope
        a_3 > 0: slope of the end sigmoids 1 / (1 + exp(-+a_3 (o -+ 1))) centred at b_+-3 = +-1.
    centre_1, centre_2
        b_1, b_2 with 0 < b_1 < b_2 < 1 (b_-i = -b_i).
    consequents
        (T_1, ..., T_5) with 0 < T_1 < ... < T_5 < 1; T_0 = 0, T_6 = 1, T_-m = -T_m.
        Rule (i, j) gives T_{i+j} (Table 1).
    surge, sway, heave, roll, pitch, yaw
        The channel scalings (input, rate and output gains).

    Vector form (29 reals): log a_0..a_3 (4); b_1, b_2 as cumulative softmax gaps of (0, 1) (2);
    T_1..T_5 likewise (5); log of (input, rate, output) gain per channel (18).
    """

    width_0: float
    width_1: float
    width_2: float
    slope: float
    centre_1: float
    centre_2: float
    consequents: tuple[float, float, float, float, float]
    surge: FuzzyScaling
    sway: FuzzyScaling
    heave: FuzzyScaling
    roll: FuzzyScaling
    pitch: FuzzyScaling
    yaw: FuzzyScaling

    kind: ClassVar[str] = "t1"
    kind_code: ClassVar[int] = layout.KIND_T1
    size: ClassVar[int] = 29

    def __post_init__(self) -> None:
        _set_floats(self, _T1_SHAPE, _positive)
        _set_floats(self, ("centre_1", "centre_2"), _number)
        if not 0.0 < self.centre_1 < self.centre_2 < 1.0:
            raise ParameterError(
                f"must satisfy 0 < centre_1 < centre_2 < 1, got {self.centre_1}, {self.centre_2}",
                field="centre_1",
            )
        raw = self.consequents
        if isinstance(raw, np.ndarray):
            raw = tuple(raw.tolist())
        if not isinstance(raw, tuple | list) or len(raw) != 5:
            raise ParameterError("must be 5 numbers T_1..T_5", field="consequents")
        values = tuple(_number(v, f"consequents[{k}]") for k, v in enumerate(raw))
        if not all(a < b for a, b in zip((0.0, *values), (*values, 1.0), strict=True)):
            raise ParameterError(f"must satisfy 0 < T_1 < ... < T_5 < 1, got {values}",
                                 field="consequents")
        object.__setattr__(self, "consequents", values)
        _check_channels(self, FuzzyScaling)

    @classmethod
    def hand_tuned(cls, model: VehicleModel | None = None) -> T1Params:
        """The documented start of the tuning, derived from the vehicle (docs/controllers.md).

        A near-linear rule base: evenly spaced centres (b = 1/3, 2/3) and consequents
        (T_m = m / 6), Gaussians that cross at 1/2 midway between centres (a = 36 ln 2 ~ 25),
        end sigmoids of slope 12. Input gains 2 (saturation at 0.5 m or 0.5 rad). This surface
        has slope du/do = du/do' = :data:`T1_ORIGIN_SLOPE` at the origin, so output gain
        kp / (2 * 0.3076) and rate gain 2 kd / kp make the small-signal behaviour that of the
        hand-tuned PID's kp, kd (:meth:`PIDParams.hand_tuned` of the same vehicle).
        """
        kp, _, kd = PIDParams.hand_tuned(model).gains().T
        input_gain = 2.0
        rate = input_gain * kd / kp
        output = kp / (input_gain * T1_ORIGIN_SLOPE)
        return cls(
            width_0=25.0, width_1=25.0, width_2=25.0, slope=12.0,
            centre_1=1.0 / 3.0, centre_2=2.0 / 3.0,
            consequents=(1.0 / 6.0, 2.0 / 6.0, 3.0 / 6.0, 4.0 / 6.0, 5.0 / 6.0),
            **{channel: FuzzyScaling(input_gain=input_gain, rate_gain=float(rate[c]),
                                     output_gain=float(output[c]))
               for c, channel in enumerate(CHANNELS)},
        )

    # ---- the rule base as arrays (eq. 40-41) -------------------------------------------------

    def centres(self) -> FloatArray:
        """(7,) MF centres b_-3..b_3 = [-1, -b_2, -b_1, 0, b_1, b_2, 1]."""
        b1, b2 = self.centre_1, self.centre_2
        return np.array([-1.0, -b2, -b1, 0.0, b1, b2, 1.0])

    def widths(self) -> FloatArray:
        """(7,) MF widths a_-3..a_3 = [a_3, a_2, a_1, a_0, a_1, a_2, a_3] (end entries: slopes)."""
        a = (self.width_0, self.width_1, self.width_2, self.slope)
        return np.array([a[3], a[2], a[1], a[0], a[1], a[2], a[3]])

    def levels(self) -> FloatArray:
        """(13,) consequent levels T_-6..T_6, strictly increasing."""
        t = np.array([0.0, *self.consequents, 1.0])
        return np.concatenate((-t[:0:-1], t))

    def scalings(self) -> FloatArray:
        """(6, 3) array of [input_gain, rate_gain, output_gain] per channel."""
        return _channel_array(self)

    # ---- optimiser vector, mapping, packing ------------------------------------------------

    def to_vector(self) -> FloatArray:
        """(29,) free reals for the optimiser."""
        shape = [free_from_positive(getattr(self, n), n) for n in _T1_SHAPE]
        centres = free_from_ordered((self.centre_1, self.centre_2), "centre_1")
        consequents = free_from_ordered(self.consequents, "consequents")
        return np.concatenate((shape, centres, consequents, _channels_free(self)))

    @classmethod
    def from_vector(cls, vector: object) -> T1Params:
        """Parameters of any (29,) real vector, always satisfying eq. 47."""
        x = free_vector(vector, cls.size, cls.__name__)
        return cls._from_free(x)

    def with_vector(self, vector: object) -> T1Params:
        """The parameters of ``vector`` (no fixed settings: :meth:`from_vector`)."""
        return type(self).from_vector(vector)

    @classmethod
    def _from_free(cls, x: FloatArray) -> T1Params:
        values: dict[str, Any] = {
            n: positive_from_free(float(v)) for n, v in zip(_T1_SHAPE, x[:4], strict=True)
        }
        values["centre_1"], values["centre_2"] = ordered_from_free(x[4:6])
        values["consequents"] = ordered_from_free(x[6:11])
        values.update(_channels_from_free(FuzzyScaling, x[11:29]))
        return cls(**values)

    def to_mapping(self) -> dict[str, Any]:
        """Named values (JSON-ready)."""
        out: dict[str, Any] = {n: getattr(self, n) for n in (*_T1_SHAPE, "centre_1", "centre_2")}
        out["consequents"] = list(self.consequents)
        out.update({channel: getattr(self, channel).to_mapping() for channel in CHANNELS})
        return out

    @classmethod
    def from_mapping(cls, data: Any) -> T1Params:
        """Inverse of :meth:`to_mapping`; every key required, no other accepted."""
        data = _check_keys(data, _T1_KEYS)
        values: dict[str, Any] = {n: data[n] for n in (*_T1_SHAPE, "centre_1", "centre_2")}
        consequents = data["consequents"]
        if not isinstance(consequents, list | tuple):
            raise ParameterError("must be a list of 5 numbers", field="consequents")
        values["consequents"] = tuple(consequents)
        values.update(_channels_from_mapping(FuzzyScaling, data))
        return cls(**values)

    def packed(self) -> FloatArray:
        """(FUZZY_SIZE,) array for the kernels: lower MFs = upper MFs, point consequents."""
        widths, levels = self.widths(), self.levels()
        return _pack_fuzzy(self.centres(), widths, widths, levels, levels, self.scalings())


def _pack_fuzzy(centres: FloatArray, upper: FloatArray, lower: FloatArray, left: FloatArray,
                right: FloatArray, scalings: FloatArray) -> FloatArray:
    """Lay the fuzzy arrays out as :mod:`uuvkit.control.layout` says."""
    # The kernels' type reduction needs ascending consequents; eq. 47's ordering, which every
    # constructor checks, gives them, so this guards the packing itself (a real error, not an
    # assert that ``python -O`` would drop).
    if not (np.all(np.diff(left) > 0) and np.all(np.diff(right) > 0)):
        raise ParameterError("consequent levels must be strictly increasing", field="consequents")
    out = np.concatenate((centres, upper, lower, left, right, scalings.T.reshape(-1)))
    if out.shape != (layout.FUZZY_SIZE,):
        raise ParameterError(f"packs to {out.shape}, not ({layout.FUZZY_SIZE},)", field="packed")
    return out


# --------------------------------------------------------------------------------------------
# Interval type-2 fuzzy
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class IT2Params:
    """The 31 variables of the interval type-2 fuzzy controller (eq. 43-47).

    Attributes
    ----------
    type1
        The 29 type-1 variables: its MFs are the upper MFs, its consequents the interval
        centres T_m, its scalings the channel scalings.
    bg
        BG > 1: each lower MF is the upper one with its width (or slope) a times BG (eq. 43, 47).
    alpha
        alpha >= 0: rule (i, j) has the interval consequent [T_{i+j} - alpha, T_{i+j} + alpha].

    Vector form (31 reals): the type-1 vector, then log(BG - 1), then sqrt(alpha).
    """

    type1: T1Params
    bg: float
    alpha: float

    kind: ClassVar[str] = "it2"
    kind_code: ClassVar[int] = layout.KIND_IT2
    size: ClassVar[int] = 31

    def __post_init__(self) -> None:
        if not isinstance(self.type1, T1Params):
            raise ParameterError("must be a T1Params", field="type1")
        bg = _number(self.bg, "bg")
        if bg <= 1.0:
            raise ParameterError(f"must be > 1, got {bg}", field="bg")
        alpha = _number(self.alpha, "alpha")
        if alpha < 0.0:
            raise ParameterError(f"must be >= 0, got {alpha}", field="alpha")
        object.__setattr__(self, "bg", bg)
        object.__setattr__(self, "alpha", alpha)

    @classmethod
    def hand_tuned(cls, model: VehicleModel | None = None) -> IT2Params:
        """The hand-tuned type-1 controller of the vehicle as upper MFs, BG = 1.5, alpha = 0.05."""
        return cls(type1=T1Params.hand_tuned(model), bg=1.5, alpha=0.05)

    def lower_widths(self) -> FloatArray:
        """(7,) widths of the lower MFs, BG times the upper ones (eq. 43)."""
        return self.bg * self.type1.widths()

    def to_vector(self) -> FloatArray:
        """(31,) free reals for the optimiser."""
        return np.concatenate((self.type1.to_vector(),
                               [free_from_above_one(self.bg, "bg"),
                                free_from_non_negative(self.alpha, "alpha")]))

    @classmethod
    def from_vector(cls, vector: object) -> IT2Params:
        """Parameters of any (31,) real vector, always satisfying eq. 47."""
        x = free_vector(vector, cls.size, cls.__name__)
        return cls(type1=T1Params._from_free(x[:29]), bg=above_one_from_free(float(x[29])),
                   alpha=non_negative_from_free(float(x[30])))

    def with_vector(self, vector: object) -> IT2Params:
        """The parameters of ``vector`` (no fixed settings: :meth:`from_vector`)."""
        return type(self).from_vector(vector)

    def to_mapping(self) -> dict[str, Any]:
        """Named values: ``{"type1": {...}, "bg": ..., "alpha": ...}``."""
        return {"type1": self.type1.to_mapping(), "bg": self.bg, "alpha": self.alpha}

    @classmethod
    def from_mapping(cls, data: Any) -> IT2Params:
        """Inverse of :meth:`to_mapping`; every key required, no other accepted."""
        data = _check_keys(data, ("type1", "bg", "alpha"))
        try:
            type1 = T1Params.from_mapping(data["type1"])
        except UuvkitError as error:
            raise error.with_prefix("type1") from None
        return cls(type1=type1, bg=data["bg"], alpha=data["alpha"])

    def packed(self) -> FloatArray:
        """(FUZZY_SIZE,) array for the kernels."""
        t1 = self.type1
        levels = t1.levels()
        return _pack_fuzzy(t1.centres(), t1.widths(), self.lower_widths(),
                           levels - self.alpha, levels + self.alpha, t1.scalings())


@runtime_checkable
class ControllerParams(Protocol):
    """What a compiled loop needs of a controller's parameters: the family's kernel code and the
    flat array the kernels read (:mod:`uuvkit.control.layout`). PID, T1 and IT2 params all have
    it; this is the one name for "some controller's parameters" in uuvkit."""

    kind: ClassVar[str]
    kind_code: ClassVar[int]

    def packed(self) -> FloatArray:
        """The flat float64 array of :mod:`uuvkit.control.layout`."""
        ...

    def to_mapping(self) -> dict[str, Any]:
        """Named values for JSON (``params.json``)."""
        ...

    def to_vector(self) -> FloatArray:
        """The free reals Nelder-Mead moves."""
        ...

    def with_vector(self, vector: object) -> ControllerParams:
        """These parameters with the free reals of ``vector``, fixed settings kept."""
        ...
