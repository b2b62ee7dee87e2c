"""Packed float layouts read by the compiled controller kernels (:mod:`uuvkit.control.kernels`).

A controller is handed to a compiled loop as an integer ``kind`` and one flat float64 array
``packed`` (``params.kind_code`` and ``params.packed()``). The offsets below are the whole
contract; they are plain ints so numba freezes them as compile-time constants.

PID (``KIND_PID``, length ``PID_SIZE`` = 25), channel c in 0..5 (surge ... yaw)::

    packed[PID_KP + c], packed[PID_KI + c], packed[PID_KD + c]
    packed[PID_TF + c]     time constant of the derivative's first-order filter, s
    packed[PID_C]          weight c of the reference's rate in the derivative, 0..1

Fuzzy, type-1 and interval type-2 alike (``KIND_T1``, ``KIND_IT2``, length ``FUZZY_SIZE`` = 65).
The seven membership functions are ordered i = -3..3; the 13 consequent levels m = -6..6 are
sorted ascending once, when the array is built (T is strictly increasing, eq. 47)::

    packed[CENTRES : CENTRES + 7]              b_i: [-1, -b_2, -b_1, 0, b_1, b_2, 1]
    packed[UPPER_WIDTHS : UPPER_WIDTHS + 7]    upper MFs' a_i: [a_3, a_2, a_1, a_0, a_1, a_2, a_3]
    packed[LOWER_WIDTHS : LOWER_WIDTHS + 7]    BG * a_i (type-1: equal to the upper ones)
    packed[LEFT_LEVELS : LEFT_LEVELS + 13]     T_m - alpha (type-1: T_m)
    packed[RIGHT_LEVELS : RIGHT_LEVELS + 13]   T_m + alpha (type-1: T_m)
    packed[INPUT_GAINS + c], packed[RATE_GAINS + c], packed[OUTPUT_GAINS + c]
"""

from __future__ import annotations

#: Kind codes of the three controller families.
KIND_PID = 0
KIND_T1 = 1
KIND_IT2 = 2

#: Number of control channels, in the order surge, sway, heave, roll, pitch, yaw.
N_CHANNELS = 6
#: Membership functions per input (eq. 39) and consequent levels T_-6..T_6 (Table 1).
N_MEMBERSHIPS = 7
N_LEVELS = 2 * N_MEMBERSHIPS - 1

PID_KP = 0
PID_KI = PID_KP + N_CHANNELS
PID_KD = PID_KI + N_CHANNELS
PID_TF = PID_KD + N_CHANNELS
PID_C = PID_TF + N_CHANNELS
PID_SIZE = PID_C + 1

CENTRES = 0
UPPER_WIDTHS = CENTRES + N_MEMBERSHIPS
LOWER_WIDTHS = UPPER_WIDTHS + N_MEMBERSHIPS
LEFT_LEVELS = LOWER_WIDTHS + N_MEMBERSHIPS
RIGHT_LEVELS = LEFT_LEVELS + N_LEVELS
INPUT_GAINS = RIGHT_LEVELS + N_LEVELS
RATE_GAINS = INPUT_GAINS + N_CHANNELS
OUTPUT_GAINS = RATE_GAINS + N_CHANNELS
FUZZY_SIZE = OUTPUT_GAINS + N_CHANNELS
