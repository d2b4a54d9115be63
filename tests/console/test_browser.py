"""The operator page in headless Chromium (Selenium): plan view and charts update, "break
line 3" raises the alarm and the event within 2 s of simulated time, a mode switch shows in
the results. Screenshots go to artefacts/console/ (ignored by git) for CI to keep."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from .conftest import start_live

ARTEFACTS = Path(__file__).resolve().parents[2] / "artefacts" / "console"


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def _wait(cond, timeout=15.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.skipif(_chromium() is None, reason="no Chromium (.ci/run installs it: apt chromium)")
def test_console_page_break_line_and_mode_switch(tmp_path):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By

    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    live = start_live()
    opts = Options()
    opts.binary_location = _chromium()
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--disable-gpu",
        "--window-size=1500,900",
    ):
        opts.add_argument(a)
    drv = shutil.which("chromedriver")
    driver = webdriver.Chrome(options=opts, service=Service(drv) if drv else Service())
    try:
        driver.get(f"{live.url}/?token={live.token}")
        frames = lambda cid: int(  # noqa: E731
            driver.find_element(By.ID, cid).get_attribute("data-frames") or 0
        )
        sim_t = lambda: float(driver.find_element(By.ID, "time").text)  # noqa: E731
        _wait(lambda: frames("plan") > 2 and frames("c-offset") > 0, 90, "first frames")
        f0, c0, t0 = frames("plan"), frames("c-tension"), sim_t()
        _wait(lambda: sim_t() > t0 + 1.0, what="the clock")
        assert frames("plan") > f0 and frames("c-tension") > c0  # plan view and charts update
        driver.save_screenshot(str(ARTEFACTS / "01-running.png"))

        t_click = sim_t()  # the page's simulated clock when the operator clicks
        driver.find_element(By.ID, "break-line-3").click()
        # the page's clock at the moment it first shows both the alarm and the event
        seen = _wait(
            lambda: driver.execute_script(
                "const has = (sel) => [...document.querySelectorAll(sel)]"
                "  .some(e => e.textContent.includes('line 3 broke'));"
                "return has('#alarms li') && has('#events li')"
                "  ? Number(document.getElementById('time').textContent) : null"
            ),
            what="the line-3 alarm and event",
        )
        t_event = [t for t, txt in live.session.events if txt.startswith("line 3 broke")][0]
        assert seen - t_click <= 2.0, (t_click, seen)
        assert t_event - t_click <= 2.0, (t_click, t_event)
        driver.save_screenshot(str(ARTEFACTS / "02-line-3-broken.png"))
        # the broken line is drawn dashed grey on the plan view: and acknowledged on click
        driver.find_element(By.CSS_SELECTOR, "#alarms li.fault button").click()
        _wait(
            lambda: driver.execute_script(
                "const a = [...document.querySelectorAll('#alarms li.fault')];"
                "return a.length > 0 && a.every(e => e.classList.contains('acked'))"
            ),
            what="the acknowledgement",
        )

        driver.find_element(By.ID, "mode-damping").click()
        _wait(lambda: driver.find_element(By.ID, "mode").text == "damping", what="mode shown")
        t_mode = live.session.snapshot()["t"]
        live.wait_t(t_mode + 1.0)
        driver.save_screenshot(str(ARTEFACTS / "03-mode-damping.png"))

        # the weather from the page: Hs 5 -> 6 m over 10 s (shown on the weather chart)
        hs_in = driver.find_element(By.ID, "w-hs")
        assert float(hs_in.get_attribute("value")) == 5.0  # the present sea, filled in
        hs_in.clear()
        hs_in.send_keys("6")
        ramp = driver.find_element(By.ID, "w-ramp")
        ramp.clear()
        ramp.send_keys("10")
        driver.find_element(By.ID, "weather-go").click()
        _wait(
            lambda: "weather -> hs 6 m over 10 s" in driver.find_element(By.ID, "reply").text,
            what="the weather reply",
        )
        t_weather = live.session.snapshot()["t"]
        live.wait_t(t_weather + 11.0)
        driver.save_screenshot(str(ARTEFACTS / "04-weather-hs-6.png"))
        driver.find_element(By.ID, "stop").click()
        _wait(lambda: live.session.done.is_set(), what="the stop")
    finally:
        driver.quit()
        live.server.stop()
    live.thread.join(timeout=30)
    res = live.session.results
    assert res is not None and not res.completed  # stopped by the operator
    ds = res.dataset
    t, mode = ds["time"].values, ds["mode"].values
    assert mode[0] == 2.0 and mode[-1] == 1.0  # positioning -> damping, in the results
    t_switch = t[np.argmax(mode == 1.0)]
    assert abs(t_switch - t_mode) <= 1.0
    ev = [e[1] for e in json.loads(ds.attrs["events"])]
    for text in (
        "operator: break line 3",
        "operator: mode -> damping",
        "operator: weather -> hs 6 m over 10 s",
        "operator: stop",
    ):
        assert text in ev
    hs = ds["weather_hs"].values
    assert np.all(hs[t < t_weather] == 5.0) and hs[-1] == pytest.approx(6.0)
    assert sorted(p.name for p in ARTEFACTS.glob("0*.png"))[:4] == [
        "01-running.png",
        "02-line-3-broken.png",
        "03-mode-damping.png",
        "04-weather-hs-6.png",
    ]


@pytest.mark.slow
@pytest.mark.skipif(_chromium() is None, reason="no Chromium (.ci/run installs it: apt chromium)")
def test_supervisor_switch_greys_and_frees_the_mode_selector():
    """hybrid-storm (Hs 2 m at the start: the rules ask for passive), dwell time 5 s."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By

    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    live = start_live(["supervisor.dwell_time=5", "output.interval=0.4"], name="hybrid-storm")
    opts = Options()
    opts.binary_location = _chromium()
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              "--window-size=1500,900"):  # fmt: skip
        opts.add_argument(a)
    drv = shutil.which("chromedriver")
    driver = webdriver.Chrome(options=opts, service=Service(drv) if drv else Service())
    modes = ("passive", "damping", "positioning", "reliability", "dp-assist")
    enabled = lambda: [driver.find_element(By.ID, f"mode-{m}").is_enabled() for m in modes]  # noqa: E731
    text = lambda i: driver.find_element(By.ID, i).text  # noqa: E731
    try:
        driver.get(f"{live.url}/?token={live.token}")
        _wait(lambda: text("supervisor-state") == "on", 90, "the supervisor shown on")
        assert not any(enabled())  # the supervisor chooses: the selector is greyed
        assert text("mode") == "passive"
        driver.find_element(By.ID, "supervisor-go").click()
        _wait(lambda: text("supervisor-state") == "off" and all(enabled()), what="selector free")
        driver.find_element(By.ID, "mode-positioning").click()
        _wait(lambda: text("mode") == "positioning", what="positioning shown")
        t_pos = live.session.snapshot()["t"]
        live.wait_t(t_pos + 8.0)  # longer than the dwell time: the operator's mode holds
        assert text("mode") == "positioning"
        driver.save_screenshot(str(ARTEFACTS / "05-supervisor-off-positioning.png"))
        driver.find_element(By.ID, "supervisor-go").click()
        _wait(lambda: text("supervisor-state") == "on" and not any(enabled()), what="greyed")
        _wait(lambda: text("mode") == "passive", what="the rules' passive again")
        driver.save_screenshot(str(ARTEFACTS / "06-supervisor-on-passive.png"))
        # the page shows the bus: let the recorder (every 0.4 s) write a row after it
        live.wait_t(live.session.snapshot()["t"] + 1.0)
        driver.find_element(By.ID, "stop").click()
        _wait(lambda: live.session.done.is_set(), what="the stop")
    finally:
        driver.quit()
        live.server.stop()
    live.thread.join(timeout=30)
    ds = live.session.results.dataset
    t, mode = ds["time"].values, ds["mode"].values
    held = (t > t_pos + 1.0) & (t < t_pos + 8.0)
    assert np.all(mode[held] == modes.index("positioning")) and mode[-1] == 0.0
    ev = [e[1] for e in json.loads(ds.attrs["events"])]
    for txt in ("operator: supervisor off", "operator: mode -> positioning",
                "operator: supervisor on (its rules choose the mode)"):  # fmt: skip
        assert txt in ev
