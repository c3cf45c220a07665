"""Robust design (tuner.analysis.robust) on a problem whose nominal and robust optima differ analytically."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.stats import norm

from tuner.analysis.robust import draws_from_bootstrap, draws_from_covariance, robust_design
from tuner.errors import TunerInputError
from tuner.problems.problem import Evaluation, FreeParameter, ParameterSpace

S = 0.5          # standard deviation of ln(theta)


@dataclass(frozen=True)
class Toy(ParameterSpace):
    """f(x; theta) = (1 - x)^2 + (theta - 1)^2 x^2, constraint x <= 0.9 in the 'constrained' variant.
    At the nominal theta = 1 the optimum is x = 1; E over ln theta ~ N(0, S^2) is
    (1 - x)^2 + v x^2 with v = E(theta - 1)^2, minimised at x = 1 / (1 + v)."""
    free: tuple = (FreeParameter("x", 0.5, 0.0, 2.0, "-"),)
    fixed: dict = field(default_factory=lambda: {"theta": 1.0})
    constraints: tuple = ()
    objective_name: str = "f"
    objective_unit: str = "-"
    calls: list = None

    def evaluate(self, X, backend=None):
        if self.calls is not None:
            self.calls.append(len(X))
        X = np.atleast_2d(X)
        names = [p.name for p in self.free]
        x = X[:, names.index("x")]
        theta = X[:, names.index("theta")] if "theta" in names else np.full(len(X), self.fixed["theta"])
        F = (1 - x) ** 2 + (theta - 1) ** 2 * x ** 2
        G = (x - 0.9)[:, None] if self.constraints else np.zeros((len(X), 0))
        return Evaluation(F=F, G=G, failed=np.zeros(len(X), bool))


def test_nominal_and_robust_optima_differ_as_analysed():
    v = np.exp(2 * S ** 2) - 2 * np.exp(S ** 2 / 2) + 1           # E(theta - 1)^2 for lognormal theta
    draws = draws_from_covariance(["theta"], [1.0], [[S ** 2]], 40000, seed=0)
    designs = np.linspace(0.3, 1.2, 91)[:, None]
    calls = []
    res = robust_design(Toy(calls=calls), designs, draws)
    assert calls == [91 * 40000 + 91]                               # one batched call
    assert designs[res.nominal_optimum, 0] == pytest.approx(1.0)
    assert designs[res.robust_optimum, 0] == pytest.approx(1 / (1 + v), abs=0.015)
    x = designs[:, 0]
    np.testing.assert_allclose(res.expected, (1 - x) ** 2 + v * x ** 2, rtol=0.03)
    # at x = 1 the objective is (theta - 1)^2; its 95th percentile c has sqrt(c) > 1, so only the upper
    # lognormal tail theta > 1 + sqrt(c) lies beyond it: c = (exp(S z_0.95) - 1)^2
    p95 = (np.exp(S * norm.ppf(0.95)) - 1) ** 2
    assert np.sqrt(p95) > 1
    assert res.band[res.nominal_optimum, 1] == pytest.approx(p95, rel=0.03)
    frame = res.to_frame()
    assert frame["robust_optimum"].sum() == 1 and "f_expected" in frame
    assert "robust optimum" in res.sentence()


def test_worst_decile_optimum():
    # 90th percentile c of (theta - 1)^2: P(1 - sqrt c <= theta <= 1 + sqrt c) = 0.9
    def coverage(c):
        r = np.sqrt(c)
        low = norm.cdf(np.log(1 - r) / S) if r < 1 else 0.0
        return norm.cdf(np.log(1 + r) / S) - low - 0.9
    c90 = brentq(coverage, 1e-6, 10.0)
    draws = draws_from_covariance(["theta"], [1.0], [[S ** 2]], 40000, seed=1)
    designs = np.linspace(0.3, 1.2, 181)[:, None]
    res = robust_design(Toy(), designs, draws, criterion="worst_decile")
    assert designs[res.robust_optimum, 0] == pytest.approx(1 / (1 + c90), abs=0.02)


def test_draws_are_lognormal_and_clipped_to_physical_ranges():
    d = draws_from_covariance(["C_1", "K_s1"], [650.0, 17300.0], np.diag([0.04, 0.01]), 20000, seed=2)
    np.testing.assert_allclose(np.std(np.log(d.values), axis=0), [0.2, 0.1], rtol=0.03)
    huge = draws_from_covariance(["F_0"], [12.8], [[100.0]], 2000, seed=3)
    assert huge.values.max() <= 1e4 and huge.n_clipped > 0           # physical range of F_0 is [0, 1e4] N
    boot = draws_from_bootstrap(["theta"], [[0.9], [1.1]], 100, seed=0)
    assert set(boot.values[:, 0]) == {0.9, 1.1}


def test_refusals():
    draws = draws_from_covariance(["theta"], [1.0], [[S ** 2]], 10, seed=0)
    with pytest.raises(TunerInputError, match="criterion"):
        robust_design(Toy(), [[0.5]], draws, criterion="median")
    with pytest.raises(TunerInputError, match="covariance"):
        draws_from_covariance(["a", "b"], [1.0, 1.0], [[1.0]], 5)
    bad = draws_from_covariance(["nope"], [1.0], [[0.1]], 5)
    with pytest.raises(TunerInputError, match="no parameter 'nope'"):
        robust_design(Toy(), [[0.5]], bad)


def test_plot_of_a_two_parameter_grid_draws_one_monotone_line_per_second_value():
    import matplotlib
    matplotlib.use("Agg")

    @dataclass(frozen=True)
    class Toy2(Toy):
        free: tuple = (FreeParameter("x", 0.5, 0.0, 2.0, "-"), FreeParameter("y", 0.0, -1.0, 1.0, "-"))

        def evaluate(self, X, backend=None):
            X = np.atleast_2d(X)
            ev = Toy.evaluate(self, X)                # reads x and theta by name
            return Evaluation(F=ev.F + X[:, [p.name for p in self.free].index("y")] ** 2, G=ev.G, failed=ev.failed)

    draws = draws_from_covariance(["theta"], [1.0], [[S ** 2]], 200, seed=0)
    xs, ys = np.meshgrid(np.linspace(0.3, 1.2, 10), [-0.5, 0.0, 0.5])
    res = robust_design(Toy2(), np.column_stack([xs.ravel(), ys.ravel()]), draws)
    ax = res.plot()
    expected_lines = [ln for ln in ax.get_lines() if ln.get_label().startswith("expected")]
    assert len(expected_lines) == 3                                   # one per value of y
    for ln in expected_lines:
        assert np.all(np.diff(ln.get_xdata()) > 0)                    # no sawtooth
        y = float(ln.get_label().split("y = ")[1].split()[0])
        np.testing.assert_allclose(ln.get_ydata() - y ** 2,          # each line is its own y's curve
                                   res.expected[res.designs[:, 1] == y] - y ** 2)
    many = robust_design(Toy2(), np.column_stack([np.linspace(0.3, 1.2, 12), np.linspace(-0.5, 0.5, 12)]), draws)
    assert not [ln for ln in many.plot(max_lines=6).get_lines() if ln.get_label().startswith("expected (")]
