"""Requirements report (issue 15 item 4): sections, embedded plots, model-test verdicts, and
the report opened in a real browser (headless Chromium driven by Selenium)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from posmoor.report.html import SECTIONS, build_report
from posmoor.report.model_test import MCLAB, model_test_requirements


def _plan(tmp_path, results):
    plan = {
        "name": "north-sea spread, synthetic storm",
        "site": {"name": "northern North Sea (stated)", "water_depth": 200.0},
        "layout": "north-sea",
        "storm": {"label": "100-year (stated)", "hs": 15.0, "tp": 16.0, "wind_speed": 38.0,
                  "current_speed": 1.0, "direction_deg": 180.0, "duration": 10800.0,
                  "source": "stated storm (site model not used)"},
        "consequence_class": 2,
        "uls": [str(p) for p in results],
        "offset_limit": 40.0,
        "thruster_assistance": {"notation": "ATA", "available_thrust": 1.5e6},
        "model_test": {"scale": 100},
    }  # fmt: skip
    p = tmp_path / "plan.yaml"
    p.write_text(yaml.safe_dump(plan))
    return p


@pytest.fixture(scope="module")
def report_path(tmp_path_factory, synthetic_results):
    tmp = tmp_path_factory.mktemp("report")
    return build_report(_plan(tmp, synthetic_results), tmp / "out")


@pytest.mark.slow  # the report builds the full static analysis (about 30 s)
def test_report_has_every_section_and_embedded_plots(report_path):
    html = report_path.read_text()
    for sid, _ in SECTIONS:
        assert f'<section id="{sid}">' in html
    assert html.count('src="data:image/png;base64,') >= 4  # plan, offset, dynamic, checks
    assert "check" in html and "pass" in html


def test_model_test_requirements_against_the_mclab():
    r = model_test_requirements(
        scale=100.0, water_depth=200.0, spread_radius=1400.0, hs=15.0, tp=16.0,
        duration=10800.0, current_speed=1.0,
    )  # fmt: skip
    items = {i["name"]: i for i in r["items"]}
    # 200 m / 100 = 2 m > 1.5 m tank; Hs 0.15 m is not below 0.15 m; Tp 1.6 s > 1.5 s.
    assert items["water depth"]["model"] == pytest.approx(2.0) and not items["water depth"]["pass"]
    assert not items["significant wave height"]["pass"]
    assert items["peak period"]["model"] == pytest.approx(1.6) and not items["peak period"]["pass"]
    assert items["storm duration"]["model"] == pytest.approx(1080.0)
    assert items["current (carriage tow)"]["pass"]
    # The spread (2.8 km across) needs a scale of 2800/6.45 = 434 to fit the width, beyond
    # the tank's recommended 50-150: no single scale passes.
    assert r["scale_range_ok"] is None
    assert items["spread diameter vs tank width"]["lambda_bounds"][0] == pytest.approx(
        2800.0 / MCLAB.width
    )


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.slow
@pytest.mark.skipif(_chromium() is None, reason="no Chromium (.ci/run installs it: apt chromium)")
def test_report_opens_in_headless_chromium(report_path):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By

    opts = Options()
    opts.binary_location = _chromium()
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu"):
        opts.add_argument(a)
    drv = shutil.which("chromedriver")
    service = Service(drv) if drv else Service()
    driver = webdriver.Chrome(options=opts, service=service)
    try:
        driver.get(Path(report_path).resolve().as_uri())
        ids = [s.get_attribute("id") for s in driver.find_elements(By.TAG_NAME, "section")]
        assert ids == [sid for sid, _ in SECTIONS]
        for sid, title in SECTIONS:
            h2 = driver.find_element(By.CSS_SELECTOR, f"section#{sid} h2")
            assert h2.text == title
        imgs = driver.find_elements(By.TAG_NAME, "img")
        assert len(imgs) >= 4
        for img in imgs:
            ok = driver.execute_script(
                "return arguments[0].complete && arguments[0].naturalWidth > 0", img
            )
            assert ok, f"image {img.get_attribute('alt')!r} did not load"
    finally:
        driver.quit()
