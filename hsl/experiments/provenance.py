"""What a training run's numbers rest on besides its code, settings and seed: the versions of
the packages that compute them and the processor's vector instructions.  XLA and NumPy pick
their kernels by the instructions a processor has, and a sum taken in another order differs
in its last bits, which training grows into another run: the same seed on the same code gives
the same run on one machine, not always on another.  Each run record carries this (it is not
part of what makes a record reusable), so a run that is not repeated elsewhere says where the
two differ."""

from __future__ import annotations

import platform as _platform
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

# the packages a training run's arithmetic goes through: networks, physics, the Fetch scenes
PACKAGES = ("jax", "jaxlib", "numpy", "mujoco", "gymnasium-robotics")
# the processor flags that choose kernels (the rest of /proc/cpuinfo's flags do not)
_SIMD = ("sse4", "avx", "fma", "amx")


def platform(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, str]:
    """This process's Python, packages and vector instructions, as a run record keeps them."""
    got = {"python": _platform.python_version(), "machine": _platform.machine()}
    for name in PACKAGES:
        try:
            got[name] = version(name)
        except PackageNotFoundError:
            pass
    got["simd"] = simd(cpuinfo)
    return got


def simd(cpuinfo: Path) -> str:
    """The vector-instruction flags of the first processor in ``cpuinfo`` (Linux's), sorted;
    empty where there is no such file."""
    try:
        text = cpuinfo.read_text(errors="replace")
    except OSError:
        return ""
    for line in text.splitlines():
        name, _, value = line.partition(":")
        if name.strip() == "flags":
            return " ".join(sorted(f for f in value.split() if f.startswith(_SIMD)))
    return ""


def differences(recorded: dict | None, now: dict | None) -> str:
    """Where two platforms differ, as a phrase for a message ("" where they do not)."""
    if not isinstance(recorded, dict) or not isinstance(now, dict):
        return "the record does not say what computed it"
    keys = [k for k in sorted(set(recorded) | set(now)) if recorded.get(k) != now.get(k)]
    return "; ".join(f"{k} {recorded.get(k, '-')}, now {now.get(k, '-')}" for k in keys)
