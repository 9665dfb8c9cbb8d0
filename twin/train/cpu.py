"""Whether bf16 autocast pays on this CPU: it needs bf16 instructions, else it is slower.

bf16 autocast (``--amp``) roughly halves a small network's training time on a CPU with bf16
matrix instructions (AMX or AVX512-BF16), and makes it about 2.5 times slower on one without
(measured on an AVX-512 Xeon that lacks them; see docs/recognition.md). The CPU's flags in
``/proc/cpuinfo`` tell which.
"""

from __future__ import annotations

#: ``/proc/cpuinfo`` flags of the instructions that make bf16 matrix products fast.
BF16_FLAGS = ("amx_bf16", "avx512_bf16")


def cpu_flags(cpuinfo: str) -> set[str]:
    """Return the flags listed in the text of ``/proc/cpuinfo`` (x86 ``flags`` lines)."""
    flags: set[str] = set()
    for line in cpuinfo.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() == "flags":
            flags.update(value.split())
    return flags


def cpu_has_bf16(cpuinfo: str | None = None) -> bool | None:
    """Whether the CPU has bf16 matrix instructions; None where it cannot be told.

    Args:
        cpuinfo: The text of ``/proc/cpuinfo`` (default: read it).
    """
    if cpuinfo is None:
        try:
            with open("/proc/cpuinfo") as f:
                cpuinfo = f.read()
        except OSError:  # not Linux
            return None
    flags = cpu_flags(cpuinfo)
    if not flags:  # no x86 flags line (another architecture): unknown
        return None
    return any(flag in flags for flag in BF16_FLAGS)


def amp_advice(device_type: str, cpuinfo: str | None = None) -> str | None:
    """Return a warning for bf16 autocast on a CPU without bf16 instructions, else None."""
    if device_type != "cpu" or cpu_has_bf16(cpuinfo) is not False:
        return None
    return ("bf16 autocast (--amp) on a CPU without bf16 instructions (" + ", ".join(BF16_FLAGS)
            + ") is slower than float32, about 2.5 times for small_cnn: leave --amp off here")
