"""One line naming the machine a benchmark ran on (benchmarks share it with other jobs)."""

from __future__ import annotations

import os
import platform


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> str:
    """CPU model, CPU count, OS and Python."""
    return (f"{cpu_model()}, {os.cpu_count()} CPUs, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}")


def load_average() -> str:
    """The 1, 5 and 15 minute load averages now, e.g. ``1.0, 1.1, 0.9`` (a measured job counts
    about 1 of it while it runs)."""
    try:
        return ", ".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def describe() -> str:
    """CPU model, CPU count, OS, Python and the load average (the machine may be shared)."""
    return f"{machine()}; load average {load_average()}"
