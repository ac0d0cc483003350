import numpy as np
import pytest


def random_controllable(rng, n, m):
    """A random (A, B) with a well-conditioned controllability structure and n distinct stable poles."""
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    poles = -rng.uniform(0.5, 5.0, n)
    if n >= 2:  # one complex pair
        re, im = -rng.uniform(0.5, 3.0), rng.uniform(0.2, 2.0)
        poles[0], poles[1] = 0, 0
        poles = poles.astype(complex)
        poles[0], poles[1] = complex(re, im), complex(re, -im)
    return A, B, poles


def assert_poles_close(got, want, rtol=1e-8, atol=1e-8):
    """Every requested pole is matched by a distinct computed one (scipy's _assert_poles_close idea)."""
    got = list(np.asarray(got, dtype=complex))
    for p in np.asarray(want, dtype=complex):
        k = int(np.argmin([abs(g - p) for g in got]))
        assert abs(got[k] - p) <= atol + rtol * abs(p), (got, want)
        got.pop(k)


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
