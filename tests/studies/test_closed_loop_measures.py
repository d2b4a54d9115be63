"""The closed-loop study's measures against analytic cases (posmoor.studies.closed_loop, pages)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

from posmoor.studies.closed_loop import resonance_energy_flow, tracked_damping_ratio
from posmoor.studies.pages import render_string, table_sections

DOFS = ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def _oscillator(wn: float, zeta: float) -> np.ndarray:
    return np.array([[0.0, 1.0], [-(wn**2), -2.0 * zeta * wn]])


class _Model:
    """Roll and pitch at nearly the same frequency, the gain adding damping to each; a surge
    mode the gain does not move. zeta_roll = 0.02 + 0.10 s, zeta_pitch = 0.03 + 0.05 s."""

    def build(self, D_rpd, observer=None):
        s = float(D_rpd[0, 0])
        blocks = [
            _oscillator(0.05, 0.5),
            _oscillator(1.00, 0.02 + 0.10 * s),
            _oscillator(1.01, 0.03 + 0.05 * s),
        ]
        A = np.zeros((6, 6))
        for k, b in enumerate(blocks):
            A[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = b
        ev = {
            n: np.linalg.eigvals(b) for n, b in zip(("surge", "roll", "pitch"), blocks, strict=True)
        }
        pick = lambda n: SimpleNamespace(eigenvalue=ev[n][np.argmax(ev[n].imag)])  # noqa: E731
        return SimpleNamespace(A=A, mode=pick)


@pytest.mark.parametrize(("dof", "z0", "dz"), [("roll", 0.02, 0.10), ("pitch", 0.03, 0.05)])
def test_tracked_damping_ratio_follows_each_of_two_close_modes(dof, z0, dz):
    # At s = 1.5 roll (0.17) is more damped than pitch (0.105): the pair crossed in damping
    # but is followed by continuation, so each keeps its own analytic ratio.
    D = np.eye(2)
    for s in (0.0, 0.5, 1.5):
        z = tracked_damping_ratio(_Model(), D, s, dof)
        assert z == pytest.approx(z0 + dz * s, rel=1e-9)


def _dataset(t, nu, nu_hat, tau):
    return xr.Dataset(
        {
            "nu": (("time", "dof"), nu),
            "nu_hat": (("time", "dof"), nu_hat),
            "tau_thrusters": (("time", "dof"), tau),
        },
        coords={"time": t, "dof": DOFS},
    )


def test_resonance_energy_flow_power_of_in_phase_moment_and_a_pure_delay_lag():
    dt, n = 0.5, 16000
    t = np.arange(n) * dt
    w = 0.17  # [rad/s], inside the roll/pitch band (0.1, 0.25)
    A, B, lz = 2.0e5, 0.01, 23.0  # thrust [N], rate amplitude [rad/s], depth [m]
    rng = np.random.default_rng(1)
    nu = np.zeros((n, 6))
    nu[:, :2] = rng.standard_normal((n, 2))  # broadband surge and sway velocity
    nu[:, 4] = B * np.sin(w * t)  # pitch rate q
    nu[:, 3] = B * np.sin(w * t)  # roll rate p
    k = 4  # observer delay in samples: 2 s
    nu_hat = np.roll(nu, k, axis=0)
    tau = np.zeros((n, 6))
    tau[:, 0] = A * np.sin(w * t)  # X: pitch moment +lz X, in phase with q
    tau[:, 1] = A * np.sin(w * t)  # Y: roll moment -lz Y, against p
    keep = t >= 200.0
    periods = {"roll": 2 * np.pi / 0.4, "pitch": 2 * np.pi / 0.3}
    out = resonance_energy_flow(_dataset(t, nu, nu_hat, tau), keep, periods, lz)
    # mean of (lz A sin)(B sin) = lz A B / 2 = 23 kW; the Butterworth passes 0.17 rad/s at
    # nearly unit gain.
    assert out["pitch_power_from_thrust_kW"] == pytest.approx(lz * A * B / 2e3, rel=0.03)
    assert out["roll_power_from_thrust_kW"] == pytest.approx(-lz * A * B / 2e3, rel=0.03)
    # A delay d lags by w d: surge at the pitch frequency 0.3, sway at the roll one 0.4.
    assert out["surge_velocity_lag_deg"] == pytest.approx(np.degrees(0.3 * k * dt), abs=1.0)
    assert out["sway_velocity_lag_deg"] == pytest.approx(np.degrees(0.4 * k * dt), abs=1.0)


def test_resonance_energy_flow_without_thrusters_is_nan():
    t = np.arange(100) * 0.5
    ds = xr.Dataset({"nu": (("time", "dof"), np.zeros((100, 6)))}, coords={"time": t, "dof": DOFS})
    out = resonance_energy_flow(ds, t >= 0, {"roll": 30.0, "pitch": 30.0}, 23.0)
    assert all(np.isnan(v) for v in out.values())


def test_table_sections_and_a_strict_template():
    text = "# T\n| a |\n\n### One\n| x | y |\n|---|---|\n\n| z |\n### Two\n| w |\n"
    s = table_sections(text)
    assert s == {"One": ["| x | y |\n|---|---|", "| z |"], "Two": ["| w |"]}
    prose = "value {{ v }} & {{ table('One', 1) }}\n"
    page = render_string(prose, {"v": 1.5, "table": lambda h, k=0: s[h][k]})
    assert page == "value 1.5 & | z |\n"  # Markdown: "&" is not escaped
    import jinja2

    with pytest.raises(jinja2.UndefinedError, match="'v' is undefined"):
        render_string(prose, {"table": lambda h, k=0: s[h][k]})
