"""``import uuvkit.control`` stays cheap: numba and scipy load only with the kernels."""

from __future__ import annotations

import subprocess
import sys


def test_importing_the_controllers_does_not_load_numba_or_scipy():
    code = (
        "import sys, uuvkit.control as c; "
        "c.center_of_sets([0.0], [1.0], [0.0], [1.0]); "
        "print(sorted(m for m in ('numba', 'scipy', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
