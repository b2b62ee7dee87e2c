"""Controller parameters: eq. 47 holds for every optimiser vector; round trips; validation."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from uuvkit.control import CHANNELS, FuzzyScaling, IT2Params, PIDGains, PIDParams, T1Params, layout
from uuvkit.errors import ParameterError


def broad(n, bound=100.0):
    return arrays(np.float64, n, elements=st.floats(-bound, bound))


def numbers(params):
    """Every named number of a parameter set, in a fixed order."""
    out = []

    def walk(value):
        if isinstance(value, dict):
            for item in value.values():
                walk(item)
        elif isinstance(value, list):
            out.extend(value)
        else:
            out.append(value)

    walk(params.to_mapping())
    return np.array(out, dtype=float)


def assert_eq47_type1(p: T1Params):
    widths = np.array([p.width_0, p.width_1, p.width_2, p.slope])
    assert np.all(np.isfinite(widths)) and np.all(widths > 0)
    assert 0.0 < p.centre_1 < p.centre_2 < 1.0
    t = (0.0, *p.consequents, 1.0)
    assert all(a < b for a, b in zip(t[:-1], t[1:], strict=True))
    gains = p.scalings()
    assert gains.shape == (6, 3) and np.all(np.isfinite(gains)) and np.all(gains > 0)
    # Symmetries of eq. 47 as the rule base sees them.
    assert np.array_equal(p.centres(), -p.centres()[::-1])
    assert np.array_equal(p.widths(), p.widths()[::-1])
    assert np.array_equal(p.levels(), -p.levels()[::-1])
    assert p.levels()[6] == 0.0 and p.levels()[12] == 1.0


@settings(max_examples=200, deadline=None)
@given(broad(29))
def test_every_t1_vector_satisfies_eq47(vector):
    assert_eq47_type1(T1Params.from_vector(vector))


@settings(max_examples=200, deadline=None)
@given(broad(31))
def test_every_it2_vector_satisfies_eq47(vector):
    p = IT2Params.from_vector(vector)
    assert_eq47_type1(p.type1)
    assert p.bg > 1.0 and np.isfinite(p.bg)
    assert p.alpha >= 0.0 and np.isfinite(p.alpha)
    assert np.all(p.lower_widths() > p.type1.widths())


@settings(max_examples=200, deadline=None)
@given(broad(18))
def test_every_pid_vector_gives_positive_gains(vector):
    gains = PIDParams.from_vector(vector).gains()
    assert np.all(np.isfinite(gains)) and np.all(gains > 0)


@pytest.mark.parametrize("cls", [PIDParams, T1Params, IT2Params])
def test_extreme_vectors_still_map_to_valid_parameters(cls):
    for value in (1e300, -1e300):
        p = cls.from_vector(np.full(cls.size, value))
        if isinstance(p, T1Params):
            assert_eq47_type1(p)
        assert np.all(np.isfinite(numbers(p)))


@pytest.mark.parametrize(("cls", "size"), [(PIDParams, 18), (T1Params, 29), (IT2Params, 31)])
def test_vector_sizes_and_independence(cls, size):
    # Exactly `size` variables: the map vector -> named numbers has full rank `size`.
    assert cls.size == size and cls.hand_tuned().to_vector().shape == (size,)
    x = cls.hand_tuned().to_vector()
    base = numbers(cls.from_vector(x))
    jacobian = np.array([(numbers(cls.from_vector(x + 1e-6 * e)) - base) / 1e-6
                         for e in np.eye(size)])
    assert np.linalg.matrix_rank(jacobian, tol=1e-8) == size


@settings(max_examples=100, deadline=None)
@given(st.sampled_from([PIDParams, T1Params, IT2Params]), st.data())
def test_vector_round_trips(cls, data):
    x = data.draw(broad(cls.size, bound=5.0))
    p = cls.from_vector(x)
    if cls is IT2Params:  # alpha = x**2: the vector holds its non-negative root
        x = np.append(x[:-1], abs(x[-1]))
    np.testing.assert_allclose(p.to_vector(), x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(numbers(cls.from_vector(p.to_vector())), numbers(p),
                               rtol=1e-12, atol=0)


@pytest.mark.parametrize("cls", [PIDParams, T1Params, IT2Params])
def test_hand_tuned_vector_round_trip_and_json_mapping(cls):
    p = cls.hand_tuned()
    np.testing.assert_allclose(numbers(cls.from_vector(p.to_vector())), numbers(p), rtol=1e-12)
    assert cls.from_mapping(json.loads(json.dumps(p.to_mapping()))) == p


def test_hand_tuned_values_are_the_documented_ones():
    t1 = T1Params.hand_tuned()
    assert t1.centre_1 == pytest.approx(1 / 3) and t1.centre_2 == pytest.approx(2 / 3)
    assert t1.consequents == pytest.approx([1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6])
    it2 = IT2Params.hand_tuned()
    assert it2.type1 == t1 and it2.bg == 1.5 and it2.alpha == 0.05
    # heave of mUUV-WJ-1 from Tables 2-3: M = m + m_aFZ = 2.36 + 1.98 kg, D = 7.35 N s/m,
    # w = 1.5 rad/s: kp = M w^2, kd = 2 M w - D, ki = kp w / 10
    heave = PIDParams.hand_tuned().heave
    assert heave.kp == pytest.approx(4.34 * 2.25)
    assert heave.kd == pytest.approx(2 * 4.34 * 1.5 - 7.35)
    assert heave.ki == pytest.approx(4.34 * 2.25 * 0.15)
    # the T1 start has the PID's small-signal gains: output gain kp / (2 x 0.3076)
    assert t1.heave.output_gain == pytest.approx(heave.kp / (2 * 0.3076))
    assert t1.heave.rate_gain == pytest.approx(2 * heave.kd / heave.kp)


def test_hand_tuned_pid_places_a_double_pole_on_every_axis_of_any_vehicle():
    import dataclasses

    from uuvkit import vehicle

    base = vehicle.preset_params()
    heavy = dataclasses.replace(base, mass=3 * base.mass, volume=3 * base.volume,
                                inertia=tuple(tuple(3 * v for v in row) for row in base.inertia))
    for params in (base, heavy):
        model = vehicle.VehicleModel(params)
        gains = PIDParams.hand_tuned(model).gains()
        mass = np.diag(model.mass_matrix)
        damping = np.array(params.linear_damping)
        limits = model.axis_limits()
        reach = np.minimum(-limits[:, 0], limits[:, 1])
        for c in range(6):
            # the documented pole, lowered when the 3 N jets can't give kp at 0.3 m / 0.15 rad
            omega = min(1.5 if c < 3 else 2.0, np.sqrt(reach[c] / (mass[c] * (0.3 if c < 3
                                                                              else 0.15))))
            kp, _, kd = gains[c]
            # M s^2 + (D + kd) s + kp: the derivative on the measurement adds to the damping
            roots = np.roots([mass[c], damping[c] + kd, kp])
            np.testing.assert_allclose(roots, [-omega, -omega], rtol=1e-6)


def test_hand_tuned_poles_are_lowered_to_what_weak_thrusters_can_give():
    """kp = M w^2 asks for at most the axis's thrust range at FULL_THRUST_ERROR: with 0.2 N jets
    (mUUV-WJ-1's layout, so surge reaches 2 x 0.2 N both ways, alone) the surge pole drops
    from 1.5 rad/s to sqrt(0.4 / (M 0.3)); the 3 N presets keep every documented pole."""
    from uuvkit import vehicle
    from uuvkit.control.params import FULL_THRUST_ERROR

    base = vehicle.preset_params()
    weak = dataclasses.replace(base, thrusters=tuple(
        dataclasses.replace(t, max_forward_thrust=0.2, max_reverse_thrust=0.2)
        for t in base.thrusters))
    model = vehicle.VehicleModel(weak)
    reach = np.minimum(-model.axis_limits()[:, 0], model.axis_limits()[:, 1])
    assert reach[0] == pytest.approx(0.4)  # XR + XL, each 0.2 N, give surge alone
    gains = PIDParams.hand_tuned(model).gains()
    mass = np.diag(model.mass_matrix)
    assert gains[0, 0] * FULL_THRUST_ERROR[0] == pytest.approx(0.4)
    assert gains[0, 0] == pytest.approx(mass[0] * 0.4 / (mass[0] * 0.3))
    assert np.all(gains[:, 0] * np.asarray(FULL_THRUST_ERROR) <= reach * (1 + 1e-12))
    for name in ("mUUV-WJ-1", "BlueROV2-Heavy", "BlueROV2"):
        m = vehicle.preset(name)
        omega = np.array([1.5] * 3 + [2.0] * 3)
        np.testing.assert_allclose(PIDParams.hand_tuned(m).gains()[:, 0],
                                   np.diag(m.mass_matrix) * omega**2, rtol=1e-12)


def test_packed_layouts():
    pid = PIDParams.hand_tuned()
    packed = pid.packed()
    assert packed.shape == (layout.PID_SIZE,)
    for c, channel in enumerate(CHANNELS):
        gains = getattr(pid, channel)
        assert packed[layout.PID_KP + c] == gains.kp
        assert packed[layout.PID_KI + c] == gains.ki
        assert packed[layout.PID_KD + c] == gains.kd
        assert packed[layout.PID_TF + c] == pytest.approx(gains.kd / (10.0 * gains.kp))
    assert packed[layout.PID_C] == 0.0
    weighted = dataclasses.replace(pid, derivative_weight=0.25)
    assert weighted.packed()[layout.PID_C] == 0.25
    np.testing.assert_array_equal(weighted.packed()[:layout.PID_C], packed[:layout.PID_C])
    it2 = IT2Params.hand_tuned()
    packed = it2.packed()
    t1 = it2.type1
    assert packed.shape == (layout.FUZZY_SIZE,)
    np.testing.assert_array_equal(packed[layout.CENTRES:layout.CENTRES + 7],
                                  [-1, -t1.centre_2, -t1.centre_1, 0, t1.centre_1, t1.centre_2, 1])
    np.testing.assert_array_equal(packed[layout.UPPER_WIDTHS:layout.UPPER_WIDTHS + 7],
                                  [t1.slope, t1.width_2, t1.width_1, t1.width_0, t1.width_1,
                                   t1.width_2, t1.slope])
    np.testing.assert_allclose(packed[layout.LOWER_WIDTHS:layout.LOWER_WIDTHS + 7],
                               1.5 * packed[layout.UPPER_WIDTHS:layout.UPPER_WIDTHS + 7])
    np.testing.assert_allclose(packed[layout.LEFT_LEVELS:layout.LEFT_LEVELS + 13],
                               t1.levels() - 0.05)
    np.testing.assert_allclose(packed[layout.RIGHT_LEVELS:layout.RIGHT_LEVELS + 13],
                               t1.levels() + 0.05)
    for c, channel in enumerate(CHANNELS):
        s = getattr(t1, channel)
        assert (packed[layout.INPUT_GAINS + c], packed[layout.RATE_GAINS + c],
                packed[layout.OUTPUT_GAINS + c]) == (s.input_gain, s.rate_gain, s.output_gain)
    # Type-1: lower = upper MFs and point consequents.
    p1 = t1.packed()
    np.testing.assert_array_equal(p1[layout.LOWER_WIDTHS:layout.LOWER_WIDTHS + 7],
                                  p1[layout.UPPER_WIDTHS:layout.UPPER_WIDTHS + 7])
    np.testing.assert_array_equal(p1[layout.LEFT_LEVELS:layout.LEFT_LEVELS + 13],
                                  p1[layout.RIGHT_LEVELS:layout.RIGHT_LEVELS + 13])


def _t1(**changes):
    values = T1Params.hand_tuned().__dict__ | changes
    return T1Params(**values)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: _t1(centre_1=0.7), "centre_1"),
        (lambda: _t1(centre_2=1.0), "centre_1"),
        (lambda: _t1(consequents=(0.1, 0.3, 0.2, 0.5, 0.9)), "consequents"),
        (lambda: _t1(consequents=(0.1, 0.2, 0.3, 0.4)), "consequents"),
        (lambda: _t1(consequents=(0.1, 0.2, 0.3, 0.4, 1.0)), "consequents"),
        (lambda: _t1(slope=0.0), "slope"),
        (lambda: _t1(width_1=float("nan")), "width_1"),
        (lambda: IT2Params(type1=T1Params.hand_tuned(), bg=1.0, alpha=0.1), "bg"),
        (lambda: IT2Params(type1=T1Params.hand_tuned(), bg=2.0, alpha=-0.1), "alpha"),
        (lambda: PIDGains(kp=1.0, ki=-1.0, kd=1.0), "ki"),
        (lambda: dataclasses.replace(PIDParams.hand_tuned(), derivative_weight=1.5),
         "derivative_weight"),
        (lambda: PIDParams.from_mapping(PIDParams.hand_tuned().to_mapping()
                                        | {"derivative_weight": "one"}), "derivative_weight"),
        (lambda: FuzzyScaling(input_gain=1.0, rate_gain=1.0, output_gain=0.0), "output_gain"),
        (lambda: _t1(surge=PIDGains(kp=1.0, ki=1.0, kd=1.0)), "surge"),
        (lambda: T1Params.from_vector(np.zeros(28)), "T1Params vector"),
        (lambda: IT2Params.from_vector(np.full(31, np.nan)), "IT2Params vector"),
    ],
)
def test_invalid_parameters_name_the_field(build, field):
    with pytest.raises(ParameterError) as caught:
        build()
    assert caught.value.field == field


def test_pid_derivative_weight_is_kept_by_json_and_by_the_tuner_vector():
    pid = dataclasses.replace(PIDParams.hand_tuned(), derivative_weight=1.0)
    data = pid.to_mapping()
    assert data["derivative_weight"] == 1.0
    assert PIDParams.from_mapping(data) == pid
    del data["derivative_weight"]  # files written before the setting existed
    assert PIDParams.from_mapping(data).derivative_weight == 0.0
    moved = pid.with_vector(pid.to_vector() + 0.1)
    assert moved.derivative_weight == 1.0
    assert moved.surge.kp == pytest.approx(pid.surge.kp * np.exp(0.1))
    assert PIDParams.from_vector(pid.to_vector()).derivative_weight == 0.0


def test_mapping_errors_name_the_nested_field():
    data = PIDParams.hand_tuned().to_mapping()
    data["roll"] = {"kp": 1.0, "ki": 1.0}
    with pytest.raises(ParameterError) as caught:
        PIDParams.from_mapping(data)
    assert caught.value.field == "roll.kd"
    data = IT2Params.hand_tuned().to_mapping()
    data["type1"]["yaw"]["rate_gain"] = -2.0
    with pytest.raises(ParameterError) as caught:
        IT2Params.from_mapping(data)
    assert caught.value.field == "type1.yaw.rate_gain"
    data = T1Params.hand_tuned().to_mapping() | {"colour": 1}
    with pytest.raises(ParameterError) as caught:
        T1Params.from_mapping(data)
    assert caught.value.field == "colour"


def test_unrepresentable_values_are_refused_by_to_vector():
    tight = _t1(consequents=(0.1, 0.1 + 1e-12, 0.3, 0.4, 0.5))
    with pytest.raises(ParameterError) as caught:
        tight.to_vector()
    assert caught.value.field == "consequents"
