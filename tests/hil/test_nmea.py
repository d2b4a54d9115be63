"""NMEA output: pynmea2 (a parser nobody here wrote) reads every sentence, checksums included,
and its values match the position reference's signals (rate, latency, faults)."""

from __future__ import annotations

import math
from datetime import UTC, datetime, timedelta

import numpy as np
import pynmea2
import pytest

from posmoor.hil import nmea
from posmoor.simulation.engine import Simulation
from tests.hil.helpers import DATUM, drain, hil_scenario, udp_listener

# WGS 84 (NIMA TR8350.2)
A_WGS84, F_WGS84 = 6378137.0, 1 / 298.257223563


def test_checksum_of_a_published_sentence():
    # the GGA example of NMEA 0183 references (gpsd's "NMEA revealed"): checksum 47
    body = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"
    assert nmea.checksum(body) == "47"
    assert nmea.sentence(body) == f"${body}*47\r\n"


def test_north_offset_is_an_arc_of_the_meridian_radius():
    # Delta lat = dn / M(lat), M = a (1 - e^2) / (1 - e^2 sin^2 lat)^1.5 (the meridian radius
    # of curvature): an independent check of the local tangent-plane conversion
    lat0, lon0 = DATUM
    e2 = F_WGS84 * (2 - F_WGS84)
    s = math.sin(math.radians(lat0))
    M = A_WGS84 * (1 - e2) / (1 - e2 * s * s) ** 1.5
    N = A_WGS84 / math.sqrt(1 - e2 * s * s)  # prime vertical radius
    lat, lon, _ = nmea.ned_to_geodetic(10.0, 0.0, 0.0, lat0, lon0, 0.0)
    assert math.radians(lat - lat0) * M == pytest.approx(10.0, rel=1e-6)
    lat, lon, _ = nmea.ned_to_geodetic(0.0, 10.0, 0.0, lat0, lon0, 0.0)
    assert math.radians(lon - lon0) * N * math.cos(math.radians(lat0)) == pytest.approx(
        10.0, rel=1e-6
    )
    back = nmea.geodetic_to_ned(*nmea.ned_to_geodetic(-37.0, 52.0, 1.5, *DATUM, 0.0), *DATUM, 0.0)
    np.testing.assert_allclose(back, [-37.0, 52.0, 1.5], atol=1e-8)


def test_angle_fields_never_print_sixty_minutes():
    s = nmea.gga(datetime(2014, 6, 1, tzinfo=UTC), 60.99999999999, -0.5, 0.0, 2)
    msg = pynmea2.parse(s.strip())
    assert msg.lat == "6100.0000000" and msg.lon_dir == "W"
    assert msg.latitude == pytest.approx(61.0, abs=1e-9)


def _seconds(t) -> float:
    return t.hour * 3600 + t.minute * 60 + t.second + t.microsecond * 1e-6


def _run_with_nmea(latency_samples: int, faults: list):
    rx, port = udp_listener()
    got: list[str] = []
    sc = hil_scenario(
        {"pacing": "none",
         "nmea": {"port": port, "datum_lat_deg": DATUM[0], "datum_lon_deg": DATUM[1],
                  "datum_height": 2.0, "start_utc": "2014-06-01T23:59:50Z"}},
        duration=16.0,
    )  # fmt: skip
    sc.sensors.position.latency_samples = latency_samples
    sc.sensors.position.faults = faults
    sim = Simulation(sc)
    emitter = next(b for b in sim.blocks if b.name == "nmea_output")
    emitter.sink = got.append
    res = sim.run()
    emitter.close()
    over_udp = drain(rx)
    rx.close()
    return sc, res.dataset, got, over_udp


def test_every_sentence_parses_and_matches_the_position_signal():
    from posmoor.sensors.config import FaultWindow

    sc, ds, sent, over_udp = _run_with_nmea(2, [FaultWindow(kind="dropout", start=6.0, end=8.0)])
    assert over_udp == sent  # every sentence went out as one datagram, in order
    ts = sc.sensors.position.sample_time
    n_samples = int(round(sc.duration / ts))  # updates at 0, ts, ..., duration - ts
    assert len(sent) == 3 * n_samples
    y = ds["y_position"]
    start = datetime(2014, 6, 1, 23, 59, 50, tzinfo=UTC)
    latency = 2 * ts
    n_fix = n_dropout = 0
    for k in range(n_samples):
        t = k * ts
        yk = y.sel(time=t, method="nearest").values
        g, h, p = (pynmea2.parse(s.strip(), check=True) for s in sent[3 * k : 3 * k + 3])
        assert all(s.endswith("\r\n") for s in sent[3 * k : 3 * k + 3])
        assert isinstance(g, pynmea2.GGA) and isinstance(h, pynmea2.HDT)
        assert type(p).__name__ == "ASHRATT"  # pynmea2's class of $PASHR attitude
        # time stamps are the measurement time, t - latency (across midnight here)
        want = ((start + timedelta(seconds=t - latency)) - start.replace(hour=0, minute=0,
                second=0)).total_seconds() % 86400.0  # fmt: skip
        assert _seconds(g.timestamp) == pytest.approx(want, abs=0.0051)
        assert _seconds(p.timestamp) == pytest.approx(want, abs=0.00051)
        if np.isnan(yk[0]):  # the dropout (the sensor's own fault window): no fix
            n_dropout += 1
            assert g.gps_qual == 0 and g.lat == "" and h.heading is None
            assert p.roll is None and int(p.aiding_status) == 0
            continue
        n_fix += 1
        assert g.gps_qual == 2
        n, e, d = nmea.geodetic_to_ned(g.latitude, g.longitude, g.altitude, *DATUM, 2.0)
        # 1e-7 arc minute of latitude is 0.19 mm; altitude is written to the mm
        assert n == pytest.approx(yk[0], abs=5e-4)
        assert e == pytest.approx(yk[1], abs=5e-4)
        assert d == pytest.approx(yk[2], abs=2e-3)
        assert float(h.heading) == pytest.approx(math.degrees(yk[5]) % 360.0, abs=6e-4)
        assert p.true_heading == pytest.approx(math.degrees(yk[5]) % 360.0, abs=6e-3)
        assert p.roll == pytest.approx(math.degrees(yk[3]), abs=6e-4)
        assert p.pitch == pytest.approx(math.degrees(yk[4]), abs=6e-4)
        assert p.heave == pytest.approx(-yk[2], abs=6e-4)
    # the dropout window [6, 8) s covers the sensor's outputs at 6.0, 6.4, ..., 7.6 s
    assert n_dropout == 5 and n_fix == n_samples - 5
