"""Resolve sensor and observer configurations into engine blocks (sensors first)."""

from __future__ import annotations

import numpy as np

from posmoor.navigation.config import ObserverConfig
from posmoor.navigation.model import (
    ControlPlantModel,
    PassiveGains,
    check_passivity,
    tune_passive,
)
from posmoor.navigation.observers import ExtendedKalmanFilter, GyroRates, PassiveObserver
from posmoor.sensors.config import SensorsConfig, resolve_sample_time
from posmoor.sensors.gyro import gyro_block
from posmoor.sensors.position import PositionReference
from posmoor.sensors.wind import WindSensor

# Full-scale reference values, Froude-scaled to the scenario (conventions.md).
T_B_FULL = 1000.0  # bias time constant [s] (references.md: MSS example)
LEVER_FULL = 40.0  # lever turning a translation scale into a rotation scale [m]


def _arr(v, default) -> np.ndarray:
    return np.asarray(default if v is None else v, dtype=float) * np.ones(6)


def resolve_passive_gains(
    cfg: ObserverConfig, scenario, model: ControlPlantModel, check: bool = True
) -> PassiveGains:
    """Passive-observer gains from the physical form of ``cfg`` (thesis eq. 3.15-3.16).

    ``omega_o`` defaults to the dominant wave frequency 2 pi / Tp; ``omega_c`` to 1.5 omega_o;
    ``T_b`` to 1000 s Froude-scaled; ``K4 = M_ii omega_c omega_4`` (omega_4 = 0.25 omega_o);
    ``K3 = omega_b K4`` (omega_b = 0.1 omega_o); then ``raw`` overrides entry by entry.
    With ``check``, raises :class:`~posmoor.navigation.model.PassivityError` (a ValueError)
    naming each DOF that breaks eq. 3.16.
    """
    wp = 2 * np.pi / scenario.waves.tp
    wo = _arr(cfg.omega_o, wp)
    wc = _arr(cfg.omega_c, 1.5 * wo)
    Tb = _arr(cfg.bias_time_constant, T_B_FULL / np.sqrt(scenario.scale))
    w4 = _arr(cfg.omega_4, 0.25 * wo)
    wb = _arr(cfg.omega_b, 0.1 * wo)
    Mii = np.diag(model.M)
    K4 = Mii * wc * w4
    K3 = wb * K4
    g = tune_passive(wo, np.asarray(cfg.lambda_w), np.asarray(cfg.zeta_n), wc, Tb, K4, K3)
    raw = cfg.raw
    if any(v is not None for v in (raw.K1, raw.K2, raw.K3, raw.K4)):
        K1 = g.K1.copy()
        if raw.K1 is not None:
            k = np.asarray(raw.K1, dtype=float)
            K1[:6] = np.diag(k[:6])
            K1[6:] = np.diag(k[6:])
        g = PassiveGains(
            omega_o=g.omega_o,
            lam=g.lam,
            zeta_n=g.zeta_n,
            omega_c=g.omega_c,
            K1=K1,
            K2=np.asarray(raw.K2, dtype=float) if raw.K2 is not None else g.K2,
            K3=np.asarray(raw.K3, dtype=float) if raw.K3 is not None else g.K3,
            K4=np.asarray(raw.K4, dtype=float) if raw.K4 is not None else g.K4,
            T_b=g.T_b,
        )
    if check:
        check_passivity(g)
    return g


def ekf_noise(cfg: ObserverConfig, sensors: SensorsConfig, scenario, model, gains):
    """Process and measurement noise of the EKF: (q_wave, q_bias, q_nu, r), each (6,).

    ``q_wave = 4 lambda omega_o^3 sigma_w^2``: the intensity that gives the wave model
    (eq. 2.35) the stationary wave-motion std sigma_w (its xi_2 = velocity of a damped
    oscillator); ``q_bias = 2 sigma_b^2 / T_b`` (Gauss-Markov with std sigma_b).
    """
    e = cfg.ekf
    L = LEVER_FULL / scenario.scale
    per = np.array([1, 1, 1, 1 / L, 1 / L, 1 / L])
    hs = scenario.waves.hs if scenario.waves.spectrum != "none" else 0.0
    sw = (
        np.asarray(e.wave_motion_std)
        if e.wave_motion_std is not None
        else np.maximum(hs / 4, 1e-3 / scenario.scale) * per
    )
    q_wave = 4 * gains.lam * gains.omega_o**3 * sw**2
    sb = np.diag(model.M) * e.bias_accel_std * per
    q_bias = 2 * sb**2 / gains.T_b
    q_nu = (e.velocity_accel_std * per) ** 2
    floor = e.measurement_std_floor / scenario.scale * per
    r = np.maximum(np.asarray(sensors.position.noise_std), floor) ** 2
    return q_wave, q_bias, q_nu, r


def gyro_cutoff(cfg: ObserverConfig, plant) -> float:
    """Gyro low-pass cut-off [rad/s]: ``cfg.gyro_cutoff`` or twice the highest of the roll and
    pitch natural frequencies."""
    if cfg.gyro_cutoff is not None:
        return float(cfg.gyro_cutoff)
    T = [plant.natural_periods.get(d, np.inf) for d in ("roll", "pitch")]
    w = max(2 * np.pi / t for t in T if np.isfinite(t))
    return 2.0 * w


def build_blocks(sensors_cfg: SensorsConfig, observer_cfg: ObserverConfig, scenario, plant) -> list:
    """Engine blocks for the configured sensors and observer, in execution order.

    Order: position reference, gyros, wind sensor, observer, gyro-aided rates. Raises
    ValueError naming the field when a sample time is below ``scenario.dt`` or not a
    multiple of it, when ``rate_source = gyro`` has no gyro, or when the passive gains break
    the passivity rule (eq. 3.16).
    """
    dt = scenario.dt
    blocks: list = []
    ps = sensors_cfg.position
    h_pos = resolve_sample_time(ps.sample_time, dt, "sensors.position.sample_time")
    if ps.enabled:
        # with reference voting (detection.voting) the voter writes y_position for the observer
        det = getattr(scenario, "detection", None)
        voted = getattr(det, "voting", None) is not None
        out = "y_position_dgnss" if voted else "y_position"
        if getattr(det, "heading_voting", None) is not None:
            out = "y_position_sensor"  # the heading voter puts in the gyrocompasses' heading
        blocks.append(PositionReference(ps, h_pos, scenario.seed, output=out))
    if sensors_cfg.gyro.enabled:
        h = resolve_sample_time(sensors_cfg.gyro.sample_time, dt, "sensors.gyro.sample_time")
        blocks.append(gyro_block(sensors_cfg.gyro, h, scenario.seed))
    if sensors_cfg.wind.enabled:
        h = resolve_sample_time(sensors_cfg.wind.sample_time, dt, "sensors.wind.sample_time")
        blocks.append(
            WindSensor(
                sensors_cfg.wind,
                h,
                scenario.seed,
                plant.wind_half,
                dt,
                scenario.wind.direction_deg,
            )
        )
    if sensors_cfg.wave_radar.enabled:
        from posmoor.sensors.wave_radar import wave_radar_block

        blocks.append(wave_radar_block(sensors_cfg.wave_radar, scenario, plant))
    if sensors_cfg.tension.enabled:
        from posmoor.sensors.tension import TensionSensor

        h = resolve_sample_time(sensors_cfg.tension.sample_time, dt, "sensors.tension.sample_time")
        blocks.append(
            TensionSensor(
                sensors_cfg.tension,
                h,
                scenario.seed,
                int(plant.ml[2].size)
                if plant.ml[2].size
                else (
                    plant.mooring_system.n_lines
                    if plant.mooring_system is not None and scenario.mooring.type == "dynamic"
                    else 0
                ),
            )
        )
    if observer_cfg.kind == "none":
        return blocks
    if not ps.enabled:
        raise ValueError(
            f"observer.kind = {observer_cfg.kind!r} needs a position reference "
            "(sensors.position.enabled = true); allowed without one: 'none'"
        )
    h_obs = resolve_sample_time(
        observer_cfg.sample_time if observer_cfg.sample_time is not None else h_pos,
        dt,
        "observer.sample_time",
    )
    model = ControlPlantModel.from_plant(plant)
    init = observer_cfg.init_from_first_fix
    aided = observer_cfg.rate_source == "gyro"
    if observer_cfg.kind == "passive":
        g = resolve_passive_gains(observer_cfg, scenario, model)
        blocks.append(PassiveObserver(model, g, h_obs, init, gyro_aided=aided))
    else:
        g = resolve_passive_gains(observer_cfg, scenario, model, check=False)
        q_wave, q_bias, q_nu, r = ekf_noise(observer_cfg, sensors_cfg, scenario, model, g)
        blocks.append(
            ExtendedKalmanFilter(
                model,
                g.omega_o,
                g.lam,
                g.T_b,
                q_wave,
                q_bias,
                q_nu,
                r,
                h_obs,
                init,
                gyro_aided=aided,
            )
        )
    if observer_cfg.rate_source == "gyro":
        if not sensors_cfg.gyro.enabled:
            raise ValueError(
                "observer.rate_source = 'gyro' needs sensors.gyro.enabled = true; "
                "allowed otherwise: 'observer'"
            )
        blocks.append(GyroRates(gyro_cutoff(observer_cfg, plant), h_obs))
    return blocks


_OBSERVER = (
    "an observer (observer.kind: passive or ekf, with sensors.position.enabled: true); or, "
    "for a simulation study, control.feedback: true-state to feed back the true state"
)
#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "eta_hat": _OBSERVER,
    "nu_hat": _OBSERVER,
    "nu_hat_model": _OBSERVER,
    "bias_hat": _OBSERVER,
    "y_position": "the position reference (sensors.position.enabled: true)",
    "y_gyro": "the rate gyros (sensors.gyro.enabled: true)",
    "y_wind": "the wind sensor (sensors.wind.enabled: true)",
    "y_tension": "the tension sensors (sensors.tension.enabled: true)",
}


def scenario_blocks(scenario, plant) -> list:
    """The sensor and observer blocks of a scenario (none without either section)."""
    if scenario.sensors is None and scenario.observer is None:
        return []
    return build_blocks(
        scenario.sensors or SensorsConfig(),
        scenario.observer or ObserverConfig(kind="none"),
        scenario,
        plant,
    )
