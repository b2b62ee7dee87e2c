"""The software and machine a report was made on (without importing the numerics)."""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata

#: Distributions whose versions a report lists, in this order.
PACKAGES = ("uuvkit", "numpy", "scipy", "numba", "matplotlib", "plotly", "click", "joblib")


def package_version(name: str) -> str:
    """Installed version of distribution ``name`` (from its metadata), or ``"not installed"``."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def cpu_count() -> int:
    """CPUs this process may use (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def environment_info() -> dict[str, str]:
    """Python, package versions, platform, processor and CPU count, as display strings."""
    info = {
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        **{name: package_version(name) for name in PACKAGES},
        "platform": platform.platform(),
        "machine": platform.machine() or "unknown",
        "processor": _processor_name(),
        "cpus": str(cpu_count()),
    }
    if sys.executable:
        info["interpreter"] = sys.executable
    return info


def _processor_name() -> str:
    """The CPU model from /proc/cpuinfo on Linux, else what :mod:`platform` says."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"
