"""Why a compiled step is not bit-identical to the numpy one on this machine.

    python benchmarks/bit_identity_limits.py [--n 100000]

Issue #18 asks for faster steps with bit-identical trajectories. The per-step code left
in Python calls numpy's transcendental ufuncs (``tanh`` in the BSC controller's
automatic input, eq. 4.4; ``exp`` and ``arccos`` in DADE, eqs. 3.5-3.6) and BLAS dot
products of 3- and 4-vectors. A numba kernel (or plain float code) computes these with
the C library's ``tanh``/``exp``/``acos`` and a left-to-right sum. This prints, on
seeded random inputs, how often each pair gives a different float: where numpy
dispatches a SIMD implementation (AVX-512 SVML on this CPU: ``np.show_runtime()``
lists the extensions found), it is not the C library's, so a fused kernel would change
the last bits of some steps, and the trajectories after them.
"""

from __future__ import annotations

import argparse
import math

import numpy as np


def mismatch(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of elements where two float arrays differ (bitwise value inequality)."""
    return float(np.mean(a != b))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    x = rng.uniform(-3.0, 3.0, args.n)
    c = rng.uniform(-1.0, 1.0, args.n)
    pairs = {
        "tanh (eq. 4.4)": (np.tanh(x), [math.tanh(v) for v in x.tolist()]),
        "exp (eq. 3.5)": (np.exp(x), [math.exp(v) for v in x.tolist()]),
        "arccos (eq. 3.6)": (np.arccos(c), [math.acos(v) for v in c.tolist()]),
        "sqrt (control)": (np.sqrt(np.abs(x)), [math.sqrt(abs(v)) for v in x.tolist()]),
    }
    simd = getattr(np.__config__, "CONFIG", {}).get("SIMD Extensions", {})
    print(f"numpy {np.__version__}, SIMD extensions found on this CPU: "
          f"{simd.get('found', 'unknown')}; {args.n} seeded random inputs per line")
    for name, (ours, libm) in pairs.items():
        print(f"numpy {name} vs the C library's: {mismatch(ours, np.array(libm)):.1%} "
              "of the values differ")
    from numba import njit

    compiled_tanh = njit(lambda a: np.tanh(a))
    print(f"numba's np.tanh in a compiled kernel vs numpy's: "
          f"{mismatch(compiled_tanh(x), np.tanh(x)):.1%} of the values differ")
    m = min(args.n, 20_000)
    u, v = rng.standard_normal((m, 3)), rng.standard_normal((m, 3))
    blas = np.array([np.dot(a, b) for a, b in zip(u, v, strict=True)])
    plain = np.array([a0 * b0 + a1 * b1 + a2 * b2
                      for (a0, a1, a2), (b0, b1, b2) in zip(u.tolist(), v.tolist(), strict=True)])
    print(f"np.dot of 3-vectors (BLAS) vs a left-to-right sum: {mismatch(blas, plain):.1%} "
          f"of {m} differ")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
