"""Population coding of docs/model.md §5 against hand-written formulas (snnref)."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.snn import coding

from snnref import gaussian_currents, soa_constant_sample, spacing


def test_encode_matches_formula(rng):
    centres = np.sort(rng.uniform(-3, 5, 12))
    sigmas = rng.uniform(0.2, 2.0, 12)
    for psi in rng.uniform(-4, 6, 20):
        np.testing.assert_allclose(coding.encode(psi, centres, sigmas, 7.5),
                                   gaussian_currents(psi, centres, sigmas, 7.5), rtol=1e-13, atol=0)
    batch = rng.uniform(-4, 6, 5)
    out = coding.encode(batch, centres, 0.7, 3.0)
    assert out.shape == (5, 12)
    np.testing.assert_allclose(out[2], gaussian_currents(batch[2], centres, np.full(12, 0.7), 3.0), rtol=1e-13)


@pytest.mark.parametrize("lo, hi", [(-170.0, -135.0), (-1.0, 1.0), (0.0, 60.0)])
def test_round_trip_interior_and_edges(lo, hi):
    """decode(encode(ψ)) with 10 evenly spaced neurons and σ = spacing, on the ideal rate =
    current profile. The error falls off fast away from the ends (truncated tails): < 0.2 %,
    0.01 %, 2e-6 of the range at ≥ 2, 3, 4 spacings from both ends. Near the ends centre-of-mass decoding is
    biased inwards by up to ≈ 0.52 spacing (≈ 5.8 % of the range), never outwards, and stays
    monotonic."""
    n = 10
    c = coding.even_centres(lo, hi, n)
    s = coding.spacing_sigma(c)
    step = (hi - lo) / (n - 1)
    psi = np.linspace(lo, hi, 901)
    est = coding.decode(coding.encode(psi, c, s, 1.0), c)
    err = est - psi
    for k, tol in ((2, 2e-3), (3, 1e-4), (4, 2e-6)):  # ≥ k spacings from both ends
        inner = (psi >= lo + k * step) & (psi <= hi - k * step)
        assert np.max(np.abs(err[inner])) < tol * (hi - lo), k
    assert np.max(np.abs(err)) < 0.06 * (hi - lo)
    assert np.max(np.abs(err)) == pytest.approx(0.520 * step, rel=0.01)  # at ψ = lo, hi
    assert np.all(err[psi < lo + step] >= 0) and np.all(err[psi > hi - step] <= 0)
    assert np.all(np.diff(est) > 0)


def test_decode_matches_centre_of_mass(rng):
    centres = np.linspace(0, 1, 8)
    rates = rng.uniform(0, 100, (6, 8))
    expected = [np.dot(r, centres) / r.sum() for r in rates]
    np.testing.assert_allclose(coding.decode(rates, centres), expected, rtol=1e-13)


@pytest.mark.parametrize("default", [np.nan, 0.0, -7.5])
def test_decode_silent_returns_default(default):
    centres = np.linspace(0, 1, 5)
    got = coding.decode(np.zeros(5), centres, default=default)
    assert np.isnan(got) if np.isnan(default) else got == default
    rates = np.array([[0, 0, 0, 0, 0], [0, 10, 0, 0, 0]], float)
    out = coding.decode(rates, centres, default=default)
    assert out[1] == 0.25
    assert np.isnan(out[0]) if np.isnan(default) else out[0] == default


def test_rates_hz():
    np.testing.assert_allclose(coding.rates_hz([0, 1, 5], 20), [0.0, 50.0, 250.0])


def test_spacing_sigma_per_spec(rng):
    c = np.sort(rng.uniform(0, 10, 9))
    np.testing.assert_allclose(coding.spacing_sigma(c), spacing(c), rtol=1e-15)
    np.testing.assert_allclose(coding.spacing_sigma([1.0, 1.5, 3.0]), [0.5, 1.5, 1.5])
    np.testing.assert_allclose(coding.spacing_sigma(np.linspace(-1, 1, 5)), np.full(5, 0.5))


def _skewed(rng, lo=0.0, hi=10.0, n=4000):
    low = rng.uniform(lo, lo + 0.2 * (hi - lo), int(0.8 * n))
    rest = rng.uniform(lo + 0.2 * (hi - lo), hi, n - low.size)
    return rng.permutation(np.concatenate((low, rest)))


def test_soa_follows_density(seed):
    samples = _skewed(np.random.default_rng(seed))
    theta = coding.soa(samples, 10, np.random.default_rng(seed + 1))
    even = coding.even_centres(samples.min(), samples.max(), 10)
    in_low = lambda x: int(np.sum(x <= 2.0))  # noqa: E731
    assert in_low(even) == 2
    assert in_low(theta) >= 4, theta
    assert np.all(np.diff(theta) >= 0)
    assert samples.min() <= theta.min() and theta.max() <= samples.max()
    again = coding.soa(samples, 10, np.random.default_rng(seed + 1))
    np.testing.assert_array_equal(theta, again)
    other = coding.soa(samples, 10, np.random.default_rng(seed + 2))
    assert not np.array_equal(theta, other)


def test_soa_update_rule_exact():
    """With every sample equal to ξ the pick order cannot matter, so the SOA must reproduce a
    hand-written docs/model.md §5 map exactly (ρ(k) = ρ0 e^(−k/K), ϑ(k) = ϑ0 e^(−k/K), ν = Gaussian in the
    unit index), starting from centres evenly spaced in [lo, hi]."""
    for xi, n, K, rho0, theta0 in ((0.3, 7, 50, 0.5, 2.0), (0.9, 10, 200, 0.2, 5.0), (0.05, 5, 10, 0.8, 1.0)):
        got = coding.soa(np.full(30, xi), n, np.random.default_rng(0), iterations=K, rho0=rho0,
                         theta0=theta0, lo=0.0, hi=1.0)
        np.testing.assert_allclose(got, soa_constant_sample(xi, n, 0.0, 1.0, K, rho0, theta0), rtol=0, atol=1e-12)
    # ϑ0 defaults to n/2
    got = coding.soa(np.full(3, 0.7), 6, np.random.default_rng(0), iterations=30, lo=0.0, hi=1.0)
    np.testing.assert_allclose(got, soa_constant_sample(0.7, 6, 0.0, 1.0, 30, 0.5, 3.0), atol=1e-12)
