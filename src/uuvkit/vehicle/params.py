"""Vehicle parameters: a frozen, validated dataclass, and its TOML form.

A vehicle is described by :class:`VehicleParams` (mass properties, hydrostatics, hydrodynamic
coefficients of eq. 20-25, thrusters of eq. 7-12). Every field is validated when the object is
built, and an error names the field (``inertia``, ``thrusters[2].direction``) and, when the data
came from a file, the file.

TOML schema
-----------
Every key below is required except ``name``, ``cruise_speed``, ``allocator``, ``sources`` and
the optional thruster keys; no other key is accepted. Vectors are TOML arrays of
numbers, the inertia a 3 x 3 array of arrays. Body frame {B}: origin at the centre of volume (where
buoyancy acts), x forward, z up (normal to the upper surface), y = z x x. The six-entry vectors
are ordered [surge, sway, heave, roll, pitch, yaw]: forces (first three, N per m/s) then moments
(last three, N m per rad/s)::

    name = "mUUV-WJ-1"                     # free text (optional)
    mass = 2.36                            # kg
    inertia = [[0.0121, 0.0, 0.0],         # kg m^2, about the centre of mass, body axes,
               [0.0, 0.0160, 0.0],         #   symmetric positive definite
               [0.0, 0.0, 0.0253]]
    center_of_mass = [0.0, 0.0, 0.0]       # m, P_G in {B}
    volume = 0.00233                       # m^3 (displaced volume V_w)
    water_density = 1000.0                 # kg/m^3 (rho_w)
    gravity = 9.806                        # m/s^2
    added_mass = [1.49, 1.23, 1.98,        # kg        (m_aFX, m_aFY, m_aFZ)       eq. 21
                  0.011, 0.0165, 0.0086]   # kg m^2    (m_aMX, m_aMY, m_aMZ)
    linear_damping = [5.67, 3.62, 7.35,    # N s/m     (D_FX, D_FY, D_FZ)          eq. 25
                      0.0155, 0.0183, 0.0126]   # N m s/rad (D_MX, D_MY, D_MZ)
    quadratic_damping = [0.0117, 0.0102, 0.00981,     # N s^2/m^2     (D_FX|u| ...)
                         0.000191, 0.000211, 0.000311]  # N m s^2/rad^2 (D_MX|u| ...)

    cruise_speed = 0.2                     # m/s, optional (default 0.2): default path speed
    allocator = "scale"                    # optional: "scale" (default), "clip", "constrained"

    [[thrusters]]                          # one table per thruster, in the order of the
    name = "XR"                            #   thrust vector (eq. 31)
    position = [0.0, 0.055, 0.0]           # m, point of action in {B}
    direction = [1.0, 0.0, 0.0]            # unit vector in {B}; a positive thrust pushes along it
    max_forward_thrust = 3.0               # N, optional (> 0; default inf: ideal)
    max_reverse_thrust = 3.0               # N, optional (> 0; default inf): range [-rev, fwd]
    thrust_curve = [0.0, 8.9, 0.0, 176.0]  # N, optional: a_0 + a_1 c + ... for a command c
    time_constant = 0.0                    # s, optional (default 0: instantaneous)

    [sources]                              # optional: field = "citation", printed by
    mass = "Table 3"                       #   `uuvkit vehicle show`

``max_thrust = F`` (the older form) sets both limits to F; a vehicle file without limits
describes ideal jets, and :func:`save_vehicle` leaves infinite limits out.

Thrusters are pure forces, no reaction torque (eq. 7-12: water jets; propeller torque is
neglected for the BlueROV2 presets as in their sources). Added mass is diagonal
(the vehicle's symmetries, eq. 21) and acts at the origin of {B}.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit import validation
from uuvkit.errors import UuvkitError, VehicleError
from uuvkit.vehicle.allocators import ALLOCATORS

Vector3 = tuple[float, float, float]
Vector6 = tuple[float, float, float, float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]

#: Cruise speed of a vehicle file without ``cruise_speed``, m/s (the paper's V_d, Table 7).
DEFAULT_CRUISE_SPEED = 0.2
#: Optional top-level keys of a vehicle file.
OPTIONAL_KEYS = ("name", "cruise_speed", "allocator", "sources")
#: Top-level fields a ``[sources]`` entry may cite.
SOURCE_KEYS = ("name", "mass", "inertia", "center_of_mass", "volume", "water_density", "gravity",
               "added_mass", "linear_damping", "quadratic_damping", "thrusters", "cruise_speed",
               "allocator")
#: A thruster direction may differ from unit length by this much (relative).
UNIT_TOLERANCE = 1e-9
#: The inertia may differ from its transpose by this much (relative to its largest entry).
SYMMETRY_TOLERANCE = 1e-12


def _number(value: Any, name: str) -> float:
    """``value`` as a finite float, or a VehicleError naming ``name``."""
    return validation.real(value, name, VehicleError)


def _vector(value: Any, length: int, name: str) -> tuple[float, ...]:
    """``value`` as a tuple of ``length`` finite floats."""
    return validation.vector(value, length, name, VehicleError)


def _positive(value: float, name: str) -> float:
    return validation.at_least(value, 0.0, name, VehicleError, strict=True)


def _non_negative(values: tuple[float, ...], name: str) -> None:
    for i, v in enumerate(values):
        validation.at_least(v, 0.0, f"{name}[{i}]", VehicleError)


#: Optional keys of a thruster table (``max_thrust`` is the old symmetric form of the two limits).
THRUSTER_OPTIONAL_KEYS = ("max_forward_thrust", "max_reverse_thrust", "max_thrust",
                          "thrust_curve", "time_constant")
#: Most coefficients a thrust curve may have (a polynomial of degree 15).
MAX_CURVE_COEFFICIENTS = 16


def _limit(value: Any, name: str) -> float:
    """A thrust limit: a number > 0 N, or inf (no limit)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise VehicleError(f"must be a number, got {type(value).__name__} {value!r}", field=name)
    if not float(value) > 0.0:  # also refuses NaN
        raise VehicleError(f"must be > 0 N (or inf), got {value}", field=name)
    return float(value)


def polynomial(coefficients: Sequence[float], x: float) -> float:
    """sum_k coefficients[k] x^k (Horner)."""
    out = 0.0
    for c in reversed(coefficients):
        out = out * x + c
    return out


@dataclass(frozen=True, kw_only=True)
class Thruster:
    """One thruster: a pure force at a fixed point of the body (eq. 7-12), with its limits.

    Parameters
    ----------
    name
        Label, unique within a vehicle (``"XR"``, ``"T1"``).
    position
        (3,) point of action in {B}, m.
    direction
        (3,) unit vector in {B}; a positive thrust (N) pushes the vehicle along it.
    max_forward_thrust
        Largest positive thrust, N, > 0 (``inf``: ideal, the default).
    max_reverse_thrust
        Largest |negative thrust|, N, > 0 (``inf``: ideal, the default): the thruster's range is
        ``[-max_reverse_thrust, max_forward_thrust]``. The closed loop
        (:func:`uuvkit.simulation.simulate`) never applies more; ``SimulationOptions.thrust_limit``
        can only tighten it. A file's ``max_thrust = F`` sets both to ``F`` (the older form).
    thrust_curve
        Optional polynomial coefficients ``(a_0, a_1, ..., a_k)``, N: thrust
        ``sum a_j c^j`` for a normalised command c in [-1, 1] (e.g. the T200 fit of von Benzon
        et al. 2022, eq. 18). Empty: none. It gives the shape of the thruster's response; its
        end values are scaled to the limits (:meth:`thrust`), so the limits stay the one source
        of the range. Must be 0 at c = 0, > 0 at c = 1 and < 0 at c = -1.
    time_constant
        First-order time constant of the thrust response, s, >= 0 (0: instantaneous, default).
    """

    name: str
    position: Vector3
    direction: Vector3
    max_forward_thrust: float = math.inf
    max_reverse_thrust: float = math.inf
    thrust_curve: tuple[float, ...] = ()
    time_constant: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise VehicleError(f"must be a non-empty string, got {self.name!r}", field="name")
        object.__setattr__(self, "position", _vector(self.position, 3, "position"))
        direction = _vector(self.direction, 3, "direction")
        norm = math.sqrt(sum(d * d for d in direction))
        if norm == 0.0:
            raise VehicleError("must be a unit vector, got the zero vector", field="direction")
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            raise VehicleError(
                f"must be a unit vector, got norm {norm:.12g} (write it with more digits)",
                field="direction",
            )
        object.__setattr__(self, "direction", direction)
        for name in ("max_forward_thrust", "max_reverse_thrust"):
            object.__setattr__(self, name, _limit(getattr(self, name), name))
        object.__setattr__(self, "thrust_curve", _curve(self.thrust_curve))
        object.__setattr__(self, "time_constant", validation.real(
            self.time_constant, "time_constant", VehicleError, low=0.0))

    @property
    def lower(self) -> float:
        """Lowest thrust, N (``-max_reverse_thrust``)."""
        return -self.max_reverse_thrust

    @property
    def upper(self) -> float:
        """Highest thrust, N (``max_forward_thrust``)."""
        return self.max_forward_thrust

    def thrust(self, command: float) -> float:
        """Thrust, N, for a normalised command in [-1, 1] (clipped to it).

        With a curve: ``curve(c) / curve(+-1)`` times the limit on that side (the curve's
        shape at the limits' scale), clipped to the range; without one, or with an infinite
        limit on that side, linear: ``c`` times the limit (``c`` N when infinite).
        """
        c = min(1.0, max(-1.0, float(command)))
        limit = self.max_forward_thrust if c >= 0.0 else self.max_reverse_thrust
        scale = limit if math.isfinite(limit) else 1.0
        if not self.thrust_curve:
            return c * scale
        end = abs(polynomial(self.thrust_curve, 1.0 if c >= 0.0 else -1.0))
        value = polynomial(self.thrust_curve, c) / end * scale
        return min(self.upper, max(self.lower, value))

    def command(self, thrust: float) -> float:
        """The normalised command in [-1, 1] whose :meth:`thrust` is ``thrust`` N (bisection;
        a thrust beyond the range gives +-1)."""
        target = float(thrust)
        low, high = (0.0, 1.0) if target >= 0.0 else (-1.0, 0.0)
        if target >= self.thrust(1.0):
            return 1.0
        if target <= self.thrust(-1.0):
            return -1.0
        for _ in range(80):
            middle = 0.5 * (low + high)
            if self.thrust(middle) < target:
                low = middle
            else:
                high = middle
        return 0.5 * (low + high)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Thruster:
        """Build from a thruster table: ``name``, ``position``, ``direction`` and the optional
        ``max_forward_thrust``, ``max_reverse_thrust`` (or the older ``max_thrust`` for both),
        ``thrust_curve``, ``time_constant``."""
        values = validation.check_keys(data, ("name", "position", "direction"),
                                       THRUSTER_OPTIONAL_KEYS, error=VehicleError,
                                       what="a thruster")
        if "max_thrust" in values:
            both = values.pop("max_thrust")
            for name in ("max_forward_thrust", "max_reverse_thrust"):
                if name in values:
                    raise VehicleError(f"give max_thrust or {name}, not both", field=name)
            limit = _limit(both, "max_thrust")
            values["max_forward_thrust"] = values["max_reverse_thrust"] = limit
        return cls(**values)

    def to_mapping(self) -> dict[str, Any]:
        """The TOML table of this thruster (plain Python values; infinite limits, an empty curve
        and a zero time constant are left out)."""
        out: dict[str, Any] = {"name": self.name, "position": list(self.position),
                               "direction": list(self.direction)}
        for name in ("max_forward_thrust", "max_reverse_thrust"):
            if math.isfinite(getattr(self, name)):
                out[name] = getattr(self, name)
        if self.thrust_curve:
            out["thrust_curve"] = list(self.thrust_curve)
        if self.time_constant:
            out["time_constant"] = self.time_constant
        return out


def _curve(value: Any) -> tuple[float, ...]:
    """A thrust curve: () or polynomial coefficients with the sign of the command on [-1, 1]."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence):
        raise VehicleError(f"must be a list of numbers, got {validation.describe(value)}",
                           field="thrust_curve")
    if not value:
        return ()
    if len(value) > MAX_CURVE_COEFFICIENTS:
        raise VehicleError(f"has {len(value)} coefficients, more than {MAX_CURVE_COEFFICIENTS}",
                           field="thrust_curve")
    coefficients = tuple(validation.real(v, f"thrust_curve[{i}]", VehicleError)
                         for i, v in enumerate(value))
    scale = max(abs(c) for c in coefficients)
    if abs(coefficients[0]) > 1e-12 * scale:
        raise VehicleError(f"must give 0 N at command 0, got {coefficients[0]:g}",
                           field="thrust_curve")
    for c in np.linspace(-1.0, 1.0, 201):
        if c != 0.0 and not polynomial(coefficients, float(c)) * c > 0.0:
            raise VehicleError(f"must push the way the command says, got "
                               f"{polynomial(coefficients, float(c)):.4g} N at command {c:.2f}",
                               field="thrust_curve")
    return coefficients


@dataclass(frozen=True, kw_only=True)
class VehicleParams:
    """Physical parameters of a vehicle (Tables 2 and 3 of the paper for mUUV-WJ-1).

    Parameters
    ----------
    mass
        m, kg, > 0.
    inertia
        I_G, (3, 3) kg m^2 about the centre of mass in body axes, symmetric positive definite.
    center_of_mass
        P_G, (3,) m in {B} (the origin of {B} is the centre of volume).
    volume
        V_w, m^3, > 0 (displaced volume; buoyancy rho_w g V_w acts at the origin of {B}, eq. 27).
    water_density
        rho_w, kg/m^3, > 0.
    gravity
        g, m/s^2, >= 0.
    added_mass
        (6,) diagonal of M_a (eq. 21), [m_aFX, m_aFY, m_aFZ] in kg and [m_aMX, m_aMY, m_aMZ]
        in kg m^2, each >= 0.
    linear_damping
        (6,) [D_FX, D_FY, D_FZ] in N s/m and [D_MX, D_MY, D_MZ] in N m s/rad (eq. 25), >= 0.
    quadratic_damping
        (6,) [D_FX|u|, ...] in N s^2/m^2 and [D_MX|u|, ...] in N m s^2/rad^2 (eq. 25), >= 0.
    thrusters
        The thrusters, in the order of the thrust vector (eq. 31); at least one, unique names.
    name
        Free-text label.
    cruise_speed
        Speed the vehicle follows a path at by default, m/s, > 0 (the default ``--speed``).
    allocator
        How tau becomes thrusts within the limits by default (``SimulationOptions.saturation
        = "auto"``): ``"scale"`` (the linear allocation scaled down as a whole), ``"clip"`` or
        ``"constrained"`` (bounded least squares, :mod:`uuvkit.vehicle.allocation`).
    sources
        Where each value comes from: (field, citation) pairs, field one of the top-level keys
        (``"thrusters"`` for every thruster table); ``uuvkit vehicle show`` prints them.

    Sequences are stored as tuples of floats, so the object is immutable and hashable.
    """

    mass: float
    inertia: Matrix3
    center_of_mass: Vector3
    volume: float
    water_density: float
    gravity: float
    added_mass: Vector6
    linear_damping: Vector6
    quadratic_damping: Vector6
    thrusters: tuple[Thruster, ...]
    name: str = field(default="vehicle")
    cruise_speed: float = DEFAULT_CRUISE_SPEED
    allocator: str = "scale"
    sources: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        put = object.__setattr__
        if not isinstance(self.name, str):
            raise VehicleError(f"must be a string, got {self.name!r}", field="name")
        put(self, "mass", _positive(_number(self.mass, "mass"), "mass"))
        put(self, "inertia", _inertia(self.inertia))
        put(self, "center_of_mass", _vector(self.center_of_mass, 3, "center_of_mass"))
        put(self, "volume", _positive(_number(self.volume, "volume"), "volume"))
        put(self, "water_density",
            _positive(_number(self.water_density, "water_density"), "water_density"))
        gravity = _number(self.gravity, "gravity")
        if gravity < 0.0:
            raise VehicleError(f"must be >= 0, got {gravity}", field="gravity")
        put(self, "gravity", gravity)
        for name in ("added_mass", "linear_damping", "quadratic_damping"):
            values = _vector(getattr(self, name), 6, name)
            _non_negative(values, name)
            put(self, name, values)
        put(self, "thrusters", _thrusters(self.thrusters))
        put(self, "cruise_speed", validation.real(self.cruise_speed, "cruise_speed",
                                                  VehicleError, low=0.0, low_open=True))
        put(self, "allocator", validation.choice(self.allocator, ALLOCATORS.names(),
                                                 "allocator", VehicleError))
        put(self, "sources", _sources(self.sources))
        _check_mass_matrix(self)

    @property
    def weight(self) -> float:
        """W = m g, N."""
        return self.mass * self.gravity

    @property
    def buoyancy(self) -> float:
        """B = rho_w g V_w, N (eq. 27)."""
        return self.water_density * self.gravity * self.volume

    @property
    def thrust_lower(self) -> tuple[float, ...]:
        """(n,) lowest thrust of each thruster, N (``-max_reverse_thrust``; -inf: ideal)."""
        return tuple(t.lower for t in self.thrusters)

    @property
    def thrust_upper(self) -> tuple[float, ...]:
        """(n,) highest thrust of each thruster, N (``max_forward_thrust``; inf: ideal)."""
        return tuple(t.upper for t in self.thrusters)

    def source(self, field_name: str) -> str:
        """The citation of a top-level field (``""`` when none is given)."""
        return dict(self.sources).get(field_name, "")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> VehicleParams:
        """Build from a mapping with the keys of the TOML schema (module docstring).

        Raises
        ------
        VehicleError
            For a missing or unknown key or any invalid value, naming the field.
        """
        required = {f.name for f in fields(cls)} - set(OPTIONAL_KEYS)
        values = _check_keys(data, required, set(OPTIONAL_KEYS))
        if "sources" in values:
            raw_sources = values["sources"]
            if not isinstance(raw_sources, Mapping):
                raise VehicleError(f"must be a table of field = \"citation\", got "
                                   f"{validation.describe(raw_sources)}", field="sources")
            values["sources"] = tuple(raw_sources.items())
        raw = values.get("thrusters")
        if isinstance(raw, str | bytes) or not isinstance(raw, Sequence):
            raise VehicleError(f"must be a list of tables, got {raw!r}", field="thrusters")
        thrusters = []
        for i, item in enumerate(raw):
            try:
                thrusters.append(Thruster.from_mapping(item))
            except UuvkitError as exc:
                raise exc.with_prefix(f"thrusters[{i}]") from None
        values["thrusters"] = tuple(thrusters)
        return cls(**values)

    def to_mapping(self) -> dict[str, Any]:
        """The TOML form (plain Python values); ``from_mapping(p.to_mapping()) == p``."""
        return {
            "name": self.name,
            "mass": self.mass,
            "inertia": [list(row) for row in self.inertia],
            "center_of_mass": list(self.center_of_mass),
            "volume": self.volume,
            "water_density": self.water_density,
            "gravity": self.gravity,
            "added_mass": list(self.added_mass),
            "linear_damping": list(self.linear_damping),
            "quadratic_damping": list(self.quadratic_damping),
            "cruise_speed": self.cruise_speed,
            "allocator": self.allocator,
            "thrusters": [t.to_mapping() for t in self.thrusters],
            **({"sources": dict(self.sources)} if self.sources else {}),
        }


def _sources(value: Any) -> tuple[tuple[str, str], ...]:
    """(field, citation) pairs for known top-level fields, sorted by field."""
    if isinstance(value, Mapping):
        value = tuple(value.items())
    allowed = SOURCE_KEYS
    out: dict[str, str] = {}
    for item in value:
        if not (isinstance(item, tuple | list) and len(item) == 2):
            raise VehicleError(f"must be (field, citation) pairs, got {item!r}", field="sources")
        key, text = item
        if key not in allowed:
            raise VehicleError(f"unknown field; sources cite {', '.join(allowed)}",
                               field=f"sources.{key}")
        if not isinstance(text, str):
            raise VehicleError(f"must be a string, got {validation.describe(text)}",
                               field=f"sources.{key}")
        out[key] = text
    return tuple(sorted(out.items()))


def _check_mass_matrix(params: VehicleParams) -> None:
    """M_RB + M_A must be positive definite (it always is for valid parts; checked once more
    after assembly, so a file can never give the integrator a singular or indefinite M)."""
    S = np.array([[0.0, -params.center_of_mass[2], params.center_of_mass[1]],
                  [params.center_of_mass[2], 0.0, -params.center_of_mass[0]],
                  [-params.center_of_mass[1], params.center_of_mass[0], 0.0]])
    m = params.mass
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = np.array(params.inertia) - m * S @ S
    M += np.diag(params.added_mass)
    smallest = float(np.linalg.eigvalsh(M)[0])
    if not smallest > 1e-12 * float(np.max(np.abs(M))):
        raise VehicleError(f"the mass matrix M_RB + M_A is not positive definite (smallest "
                           f"eigenvalue {smallest:.6g})", field="inertia")


def _check_keys(data: Any, required: set[str], optional: set[str]) -> dict[str, Any]:
    """A copy of ``data`` after checking it is a mapping with exactly the allowed keys."""
    return validation.check_keys(data, sorted(required), sorted(optional), error=VehicleError,
                                 what="a vehicle table")


def _inertia(value: Any) -> Matrix3:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 3:
        raise VehicleError(f"must be a 3 x 3 list of lists, got {value!r}", field="inertia")
    rows = tuple(_vector(row, 3, f"inertia[{i}]") for i, row in enumerate(value))
    matrix = np.array(rows)
    scale = float(np.max(np.abs(matrix)))
    if float(np.max(np.abs(matrix - matrix.T))) > SYMMETRY_TOLERANCE * max(scale, 1e-300):
        raise VehicleError("must be symmetric", field="inertia")
    smallest = float(np.linalg.eigvalsh(matrix)[0])
    if not smallest > 0.0:
        raise VehicleError(
            f"must be positive definite, smallest eigenvalue {smallest:.6g} kg m^2",
            field="inertia",
        )
    return rows  # type: ignore[return-value]


#: Most thrusters a vehicle may have (the configuration matrix is 6 x n, allocation n x 6).
MAX_THRUSTERS = 64


def _thrusters(value: Any) -> tuple[Thruster, ...]:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or not value:
        raise VehicleError(f"must be a non-empty list of thrusters (without one the vehicle has "
                           f"no authority in any direction), got {validation.describe(value)}",
                           field="thrusters")
    if len(value) > MAX_THRUSTERS:
        raise VehicleError(f"has {len(value)} thrusters, more than the {MAX_THRUSTERS} uuvkit "
                           "takes", field="thrusters")
    seen: set[str] = set()
    for i, thruster in enumerate(value):
        if not isinstance(thruster, Thruster):
            raise VehicleError(f"must be a Thruster, got {type(thruster).__name__}",
                               field=f"thrusters[{i}]")
        if thruster.name in seen:
            raise VehicleError(f"duplicated thruster name {thruster.name!r}",
                               field=f"thrusters[{i}].name")
        seen.add(thruster.name)
    return tuple(value)


def load_vehicle(path: str | os.PathLike[str]) -> VehicleParams:
    """Read vehicle parameters from a TOML file (schema in the module docstring).

    Raises
    ------
    InvalidInputError
        For an unreadable or malformed file; a VehicleError names the file and the field.
    """
    from uuvkit.io import load_with_source

    params: VehicleParams = load_with_source(path, VehicleParams.from_mapping)
    return params


def save_vehicle(params: VehicleParams, path: str | os.PathLike[str]) -> Path:
    """Write ``params`` as commented TOML atomically (:func:`vehicle_toml`); :func:`load_vehicle`
    reads back an equal object."""
    from uuvkit.io import atomic_write_text

    return atomic_write_text(path, vehicle_toml(params))


# -- commented TOML (`uuvkit vehicle show`, save_vehicle) ------------------------------------

#: Unit (and meaning) of each top-level field, for the comments.
UNITS = {
    "name": "free text",
    "mass": "kg",
    "inertia": "kg m^2, about the centre of mass, body axes",
    "center_of_mass": "m, P_G in {B} (origin: centre of buoyancy, x fwd, y left, z up)",
    "volume": "m^3, displaced volume",
    "water_density": "kg/m^3",
    "gravity": "m/s^2",
    "added_mass": "kg (surge, sway, heave), kg m^2 (roll, pitch, yaw)",
    "linear_damping": "N s/m (x3), N m s/rad (x3)",
    "quadratic_damping": "N s^2/m^2 (x3), N m s^2/rad^2 (x3)",
    "cruise_speed": "m/s, default path speed",
    "allocator": "scale | clip | constrained",
}
#: Unit of each thruster field.
THRUSTER_UNITS = {
    "name": "label",
    "position": "m, in {B}",
    "direction": "unit vector in {B}, positive thrust",
    "max_forward_thrust": "N",
    "max_reverse_thrust": "N, magnitude of the most negative thrust",
    "thrust_curve": "N per c^0, c^1, ... of the normalised command c",
    "time_constant": "s",
}


def _value(value: Any) -> str:
    """A TOML literal: floats exactly (repr), strings quoted, lists inline."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, int | float):
        number = float(value)
        if not math.isfinite(number):
            raise ValueError("an infinite value has no TOML form here; leave the field out")
        return repr(number)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def _line(key: str, value: Any, comment: str) -> str:
    text = f"{key} = {_value(value)}"
    return f"{text:<40}  # {comment}" if comment else text


def vehicle_toml(params: VehicleParams) -> str:
    """``params`` as commented TOML: ``load_vehicle`` of the text gives ``params`` back."""
    data = params.to_mapping()
    thrusters = data.pop("thrusters")
    sources = data.pop("sources", {})
    lines = [f"# {params.name}: a uuvkit vehicle file (schema: docs/vehicle.md)"]
    for key, value in data.items():
        cited = sources.get(key, "")
        lines.append(_line(key, value, "; ".join(x for x in (UNITS.get(key, ""), cited) if x)))
    cited = sources.get("thrusters", "")
    for thruster in thrusters:
        lines.append("")
        first = thruster is thrusters[0]
        lines.append("[[thrusters]]" + (f"  # {cited}" if cited and first else ""))
        for key, value in thruster.items():
            lines.append(_line(key, value, THRUSTER_UNITS.get(key, "")))
    if sources:
        lines.append("")
        lines.append("[sources]")
        lines.extend(_line(key, text, "") for key, text in sources.items())
    return "\n".join(lines) + "\n"
