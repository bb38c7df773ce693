"""Part runners' checks fed failing inputs: each judge must be able to say FAIL.

The cost part's checks are separate functions and are fed made-up curves; the lens part's
checks are written inside its runner, so a wrong Eq. 13 is injected there and the runner's
own checks must catch it (the dof and light-field runners are covered the same way where
their checks cannot be reached alone).
"""

from __future__ import annotations

import math

from compare.cost.curves import ConvergenceFit, Curve
from compare.parts import cost as cost_part
from compare.parts import lens as lens_part


def _curve(slope: float | None = -0.5, best_rmse: float = 0.01, ref_noise: float = 0.001,
           blur_errors: tuple[float, ...] = (0.05, 0.005)) -> Curve:
    points = [{"rays": 10**k, "samples": 10**k, "seconds": float(k), "rmse": best_rmse * (i + 1),
               "blur_error": e} for i, (k, e) in enumerate(zip((5, 6), blur_errors, strict=True))]
    fit = None if slope is None else ConvergenceFit(slope, 0.0, 0.01, 5)
    return Curve(engine="paraxial", scene="dof", knob="rays", metric="rmse_corrected",
                 points=points, reference={"noise_rmse": ref_noise, "setting": 10**8}, fit=fit)


def test_cost_slope_check_fails_off_the_monte_carlo_band():
    assert cost_part._slope_check(_curve(-0.5), "s").passed
    assert not cost_part._slope_check(_curve(-0.2), "s").passed      # converging too slowly
    assert not cost_part._slope_check(_curve(-1.0), "s").passed      # suspiciously fast
    assert not cost_part._slope_check(_curve(None), "s").passed      # no fit at all


def test_cost_reference_check_fails_for_a_noisy_reference():
    assert cost_part._ref_check(_curve(ref_noise=0.001)).passed
    assert not cost_part._ref_check(_curve(ref_noise=0.009)).passed  # 0.9 of the best


def test_cost_edge_check_fails_when_the_blur_tolerance_is_never_reached():
    assert cost_part._edge_check(_curve(blur_errors=(0.05, 0.001))).passed
    assert not cost_part._edge_check(_curve(blur_errors=(0.5, 0.2))).passed
    assert not cost_part._edge_check(_curve(blur_errors=(0.001, math.nan))).passed


def test_lens_runner_checks_catch_a_wrong_eq13(tmp_path, monkeypatch):
    real = lens_part.image_distance

    def off_by_a_part_per_billion(z1, f):
        return real(z1, f) * (1 + 1e-9)

    monkeypatch.setattr(lens_part, "image_distance", off_by_a_part_per_billion)
    res = lens_part.run(tmp_path, quick=True, seed=0, progress=False)
    failed = {c.name for c in res.checks if not c.passed}
    assert "eq13_vs_matrix" in failed and not res.passed


def test_lens_runner_checks_catch_a_wrong_eq15(tmp_path, monkeypatch):
    real = lens_part.magnification
    monkeypatch.setattr(lens_part, "magnification", lambda z1, f: real(z1, f) * (1 + 1e-9))
    res = lens_part.run(tmp_path, quick=True, seed=0, progress=False)
    assert "eq15_vs_matrix" in {c.name for c in res.checks if not c.passed}
