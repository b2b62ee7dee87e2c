"""The colours of series, in one place: one fixed colour per optimiser and per controller,
from the colour-blind-safe palette of Okabe and Ito (2008), the same on every page, figure and
report (``docs/report.md``).

The optimisers (ICA, PSO, ABC, CMA-ES, DE) are shown together in the optimiser study's
figures, the controllers (PID, T1FLC, IT2FLC) together in the tracking plots, and the three
paper optimisers' paths beside the three controllers' trajectories in the reproduction's 3-D
views; in each of these groups every two colours differ by at least :data:`MIN_DELTA_E` (CIE76
colour difference) for normal colour vision, and by :data:`MIN_DELTA_E_DICHROMAT` for each of
the three dichromacies as Machado, Oliveira and Fernandes (2009) simulate them
(``tests/report/test_colours.py``). plotly's defaults, which the pages used before, gave ABC
``#00cc96`` and IT2FLC ``#19d3f3``: 49 apart for normal vision, but two bright blue-greens of one
lightness, and only 9.9 apart for a tritanope. A series of another name (a
"robust path", a "mission") takes the first palette colour no named series of the same view
has taken.

Machado, G. M., Oliveira, M. M. and Fernandes, L. A. F. (2009), "A physiologically-based model
for simulation of color vision deficiency", IEEE TVCG 15(6), 1291-1298 (matrices at severity 1).
Okabe, M. and Ito, K. (2008), "Color Universal Design (CUD): how to make figures and
presentations that are friendly to colorblind people", https://jfly.uni-koeln.de/color/.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

#: The Okabe-Ito palette, by name.
OKABE_ITO = {
    "blue": "#0072b2", "vermillion": "#d55e00", "bluish green": "#009e73",
    "reddish purple": "#cc79a7", "orange": "#e69f00", "sky blue": "#56b4e9",
    "black": "#000000", "yellow": "#f0e442",
}
#: The fixed colour of each optimiser and controller (keys: their registry names).
SERIES_COLOURS = {
    "ica": OKABE_ITO["blue"], "pso": OKABE_ITO["vermillion"],
    "abc": OKABE_ITO["bluish green"], "cmaes": OKABE_ITO["reddish purple"],
    "de": OKABE_ITO["black"],
    "pid": OKABE_ITO["orange"], "t1": OKABE_ITO["sky blue"], "it2": OKABE_ITO["reddish purple"],
}
#: Series that are shown together, whose colours must differ by :data:`MIN_DELTA_E`.
SHOWN_TOGETHER = (("ica", "pso", "abc", "cmaes", "de"), ("pid", "t1", "it2"),
                  ("ica", "pso", "abc", "pid", "t1", "it2"))
#: Least CIE76 difference between two colours shown together (20: told apart at a glance;
#: 2.3 is the just-noticeable difference).
MIN_DELTA_E = 20.0
#: Least CIE76 difference of two such colours as a protanope, deuteranope or tritanope sees them.
MIN_DELTA_E_DICHROMAT = 15.0
#: Machado et al. (2009), severity 1: linear-RGB matrices simulating each dichromacy.
DICHROMACY = {
    "protanopia": ((0.152286, 1.052583, -0.204868), (0.114503, 0.786281, 0.099216),
                   (-0.003882, -0.048116, 1.051998)),
    "deuteranopia": ((0.367322, 0.860646, -0.227968), (0.280085, 0.672501, 0.047413),
                     (-0.011820, 0.042940, 0.968881)),
    "tritanopia": ((1.255528, -0.076749, -0.178779), (-0.078411, 0.930809, 0.147602),
                   (0.004733, 0.691367, 0.303900)),
}
#: Other spellings of the series names (``T1FLC``, ``CMA-ES``).
_ALIASES = {"t1flc": "t1", "it2flc": "it2", "cma-es": "cmaes", "cma": "cmaes"}
_WORD = re.compile(r"[a-z0-9-]+")


def series_key(name: str) -> str | None:
    """The optimiser or controller a series' name starts with (``"ica best path"`` ->
    ``"ica"``, ``"paper's ICA"`` -> ``"ica"``, ``"IT2FLC"`` -> ``"it2"``), or None."""
    for word in _WORD.findall(name.lower()):
        word = _ALIASES.get(word, word)
        if word in SERIES_COLOURS:
            return word
        for prefix in ("ica", "pso", "abc"):  # tuned variants: "ica-tuned", "ica_v2"
            if word.startswith(prefix + "-"):
                return prefix
    return None


def assign_colours(names: Iterable[str]) -> dict[str, str]:
    """A colour per series name: an optimiser's or controller's own, else the first palette
    colour not yet taken in this set (in the palette's order; cycled if all are taken)."""
    ordered = list(dict.fromkeys(names))
    chosen = {n: SERIES_COLOURS[k] for n in ordered if (k := series_key(n)) is not None}
    free = [c for c in OKABE_ITO.values() if c not in chosen.values()] or list(
        OKABE_ITO.values())
    others = [n for n in ordered if n not in chosen]
    chosen |= {n: free[i % len(free)] for i, n in enumerate(others)}
    return {n: chosen[n] for n in ordered}


def _linear(channel: float) -> float:
    """sRGB companding undone (IEC 61966-2-1)."""
    return channel / 12.92 if channel <= 0.04045 else ((channel + 0.055) / 1.055) ** 2.4


def _encoded(channel: float) -> float:
    """sRGB companding (IEC 61966-2-1) of a linear channel, clipped to [0, 1]."""
    c = min(max(channel, 0.0), 1.0)
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def linear_rgb(hex_colour: str) -> tuple[float, float, float]:
    """The linear-light RGB (0..1) of an sRGB colour ``#rrggbb``."""
    r, g, b = (_linear(int(hex_colour[k:k + 2], 16) / 255) for k in (1, 3, 5))
    return r, g, b


def as_seen_with(hex_colour: str, dichromacy: str) -> str:
    """The colour as a viewer with ``dichromacy`` (a key of :data:`DICHROMACY`) sees it."""
    rgb = linear_rgb(hex_colour)
    seen = (sum(m * c for m, c in zip(row, rgb, strict=True)) for row in DICHROMACY[dichromacy])
    return "#" + "".join(f"{round(_encoded(v) * 255):02x}" for v in seen)


def lab(hex_colour: str) -> tuple[float, float, float]:
    """CIE L*a*b* (D65 white) of an sRGB colour ``#rrggbb``."""
    r, g, b = linear_rgb(hex_colour)
    xyz = (0.4124 * r + 0.3576 * g + 0.1805 * b, 0.2126 * r + 0.7152 * g + 0.0722 * b,
           0.0193 * r + 0.1192 * g + 0.9505 * b)
    white = (0.95047, 1.0, 1.08883)

    def f(t: float) -> float:
        return t ** (1 / 3) if t > (6 / 29) ** 3 else t / (3 * (6 / 29) ** 2) + 4 / 29

    fx, fy, fz = (f(v / w) for v, w in zip(xyz, white, strict=True))
    return 116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)


def delta_e76(first: str, second: str) -> float:
    """CIE76 colour difference: the Euclidean distance of the two colours in L*a*b*."""
    a, b = lab(first), lab(second)
    return float(sum((x - y) ** 2 for x, y in zip(a, b, strict=True)) ** 0.5)
