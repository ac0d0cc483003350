"""Deterministic random pole-placement problems shared by the Rust tests and the Python tools.

The generator is splitmix64 with uniform draws `(z >> 11) * 2**-53`; every float operation below
is a single IEEE operation, so `crates/luenberger/tests/common/mod.rs` (`SplitMix64`, `make_case`) reproduces the same
matrices bit for bit. Keep both in sync.
"""
import math

import numpy as np

MASK = (1 << 64) - 1


class SplitMix64:
    def __init__(self, seed):
        self.state = seed & MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def uniform(self):
        return float(self.next_u64() >> 11) * (2.0 ** -53)

    def range(self, lo, hi):
        return lo + (hi - lo) * self.uniform()


def make_case(seed, n, m):
    """A (n x n), B (n x m) uniform in [-1, 1] (row-major draws), n poles: real or conjugate pairs."""
    rng = SplitMix64(seed)
    a = np.array([rng.range(-1.0, 1.0) for _ in range(n * n)]).reshape(n, n)
    b = np.array([rng.range(-1.0, 1.0) for _ in range(n * m)]).reshape(n, m)
    rho = math.sqrt(n / 3.0)
    poles = []
    while len(poles) < n:
        pair = (n - len(poles)) >= 2 and rng.uniform() < 0.5
        re = -rho * (0.1 + 0.9 * rng.uniform())
        if pair:
            im = rho * (0.1 + 0.9 * rng.uniform())
            poles += [complex(re, im), complex(re, -im)]
        else:
            poles.append(complex(re, 0.0))
    return a, b, np.array(poles)


def sweep_cases():
    """(seed, n, m) of the small sweep (500 cases, n = 4..30) and the large one (20 cases, n = 50..100)."""
    small = []
    for i in range(500):
        n = 4 + i % 27
        m = 1 + (i * 7) % (n // 2)
        small.append((1000 + i, n, m))
    large = []
    for j in range(20):
        n = 50 + (j * 50) // 19
        m = 1 + (j * 11) % (n // 2)
        large.append((5000 + j, n, m))
    return small, large


def kappa_unit_columns(x):
    """2-norm condition number of x after scaling every column to unit 2-norm."""
    x = np.asarray(x, dtype=complex)
    x = x / np.linalg.norm(x, axis=0)
    s = np.linalg.svd(x, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def max_relative_pole_error(computed, requested):
    """Largest |achieved - requested| / max(1, |requested|) after an optimal pairwise matching."""
    from scipy.optimize import linear_sum_assignment

    computed = np.asarray(computed, dtype=complex)
    requested = np.asarray(requested, dtype=complex)
    scale = np.maximum(1.0, np.abs(requested))
    cost = np.abs(computed[None, :] - requested[:, None]) / scale[:, None]
    rows, cols = linear_sum_assignment(cost ** 2)
    return float(np.max(cost[rows, cols]))
