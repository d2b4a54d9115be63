"""The whitened residual CUSUM (issue 13, leeward breaks): with the residual's full noise
covariance the log-likelihood-ratio increments have the statistics the threshold design
assumes, a weak (leeward) break is found sooner than with the diagonal, and a covariance that
is not one is refused by name."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.supervision.config import ResidualLineBreakConfig
from posmoor.supervision.detectors import ResidualLineBreakDetector

STD = np.array([1.0e6, 2.0e5, 1.0e6])  # [N, N, N m]
RHO_YN = 0.9  # sway force and yaw moment of the environment move together
# a leeward-like line (small load, Y and N of opposite sign against the noise's correlation)
# and a yaw-dominant one
F = np.array([[-0.5e6, 0.45e6, -1.3e6], [0.8e6, 1.0e6, 2.0e7]])
TS = 10.0


def _cfg(whitened: bool) -> ResidualLineBreakConfig:
    return ResidualLineBreakConfig(
        sample_time=TS,
        noise_std=STD.tolist(),
        noise_correlation=[0.0, 0.0, RHO_YN] if whitened else None,
        warmup=600.0,
        baseline_time_constant=1e5,  # a baseline that does not follow the break
        mean_time_between_false_alarms=3.6e6,
        isolation_time=20.0,
    )


def _noise(rng, n):
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, RHO_YN], [0.0, RHO_YN, 1.0]]) * np.outer(STD, STD)
    return rng.multivariate_normal(np.zeros(3), C, size=n)


def test_whitened_increments_have_the_designed_mean_and_variance():
    """s = d' W r - q/2 with r ~ N(0, Sigma): mean -q/2, variance q (what Siegmund's ARL and
    the threshold assume); the diagonal weights give a variance off by the correlation."""
    rng = np.random.default_rng(1)
    r = _noise(rng, 40000)
    d = -F[0]
    for whitened, close in ((True, True), (False, False)):
        W = np.asarray(_cfg(whitened).weight_matrix())
        q = d @ W @ d
        s = r @ W @ d - 0.5 * q
        se_mean, se_var = np.sqrt(q / r.shape[0]), q * np.sqrt(2.0 / r.shape[0])
        if close:
            assert abs(s.mean() + 0.5 * q) < 5 * se_mean
            assert abs(s.var() - q) < 5 * se_var
        else:
            # along this line the correlated Y and N noise mostly cancels: the diagonal
            # design fears four times the noise there is (so it is slow, not noisy)
            assert s.var() < 0.5 * q


def test_whitened_cusum_quiet_for_24_h_and_quicker_on_a_leeward_break():
    rng = np.random.default_rng(7)
    n_ff = int(24 * 3600 / TS)
    det = ResidualLineBreakDetector(_cfg(True), F)
    for k, r in enumerate(_noise(rng, n_ff)):
        det.step(k * TS, r, F)
    assert not det.events  # design: one false alarm in 1000 h for both lines

    delays = {True: [], False: []}
    t_break, n = 1200.0, 200
    for seed in range(12):
        r = _noise(np.random.default_rng(100 + seed), n)
        t = np.arange(n) * TS
        r[t >= t_break] -= F[0]  # the leeward line breaks: the residual steps by -F
        for whitened in (True, False):
            det = ResidualLineBreakDetector(_cfg(whitened), F)
            for k in range(n):
                det.step(t[k], r[k], F)
            found = [e.time for e in det.events if e.kind == "detection"]
            delays[whitened].append(found[0] - t_break if found else np.inf)
    w, dg = np.array(delays[True]), np.array(delays[False])
    assert np.all(w <= dg) and np.median(w) < 0.5 * np.median(dg)
    # Siegmund's mean delay of the whitened design, to within two samples
    det = ResidualLineBreakDetector(_cfg(True), F)
    assert np.mean(w) < det.expected_delay[0] + 2 * TS


@pytest.mark.parametrize("rho", [[0.0, 0.0, 1.0], [0.9, 0.9, -0.9]])
def test_a_correlation_that_is_not_a_covariance_is_refused(rho):
    with pytest.raises(ValidationError, match="noise_correlation"):
        ResidualLineBreakConfig(noise_correlation=rho)
