"""Which vector instruction set torch's CPU kernels run with, and the next narrower one.

torch picks its kernels by the CPU (`torch.backends.cpu.get_cpu_capability()`); the environment
variable ATEN_CPU_CAPABILITY caps it. Kernels of other widths may round otherwise, so results
that depend on rounding (mlpcpg's `numerics` tests) are checked under a narrower cap too:

    ATEN_CPU_CAPABILITY="$(python -m mlpcpg.capability narrower)" pytest -m numerics
"""

from __future__ import annotations

import sys

#: torch's x86-64 capabilities, widest first, as ATEN_CPU_CAPABILITY names them.
X86_LADDER = ("avx512", "avx2", "default")


def current() -> str:
    """The capability torch's CPU kernels run with here ('avx512', 'avx2', 'default', ...)."""
    import torch

    return torch.backends.cpu.get_cpu_capability().lower()


def narrower(capability: str) -> str:
    """The next narrower capability on the x86-64 ladder; 'default' stays 'default', and a
    capability of another architecture (vsx, zvector, sve) falls back to 'default'."""
    capability = capability.lower()
    if capability not in X86_LADDER:
        return "default"
    return X86_LADDER[min(X86_LADDER.index(capability) + 1, len(X86_LADDER) - 1)]


def main(argv: list[str]) -> int:
    if argv != ["narrower"] and argv != ["current"]:
        print("usage: python -m mlpcpg.capability current|narrower", file=sys.stderr)
        return 2
    print(current() if argv == ["current"] else narrower(current()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
