"""The dashboard in a real browser: Debian's headless Chromium opens the web viewer that a tiny run streamed to,
and its screenshot shows the map (the path's colour) and plotted curves. The PNG stays as an artifact in
out/browser/dashboard.png. Skipped where Chromium is not installed (`make test` installs it where it can)."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
from PIL import Image

from selfnav.agent.config import apply_overrides, preset
from selfnav.dashboards.serve import start_viewer
from selfnav.runtime.runs import run_debug

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
PATH_RGB = (230, 60, 40)  # dashboards.live: the episode's path on the map

pytestmark = pytest.mark.skipif(CHROMIUM is None or CHROMEDRIVER is None,
                                reason="Debian's chromium and chromium-driver are not installed")


def _near(img: np.ndarray, rgb, tol: int = 30) -> int:
    return int((np.abs(img.astype(int) - np.array(rgb)).max(-1) <= tol).sum())


def _regions(img: np.ndarray):
    """The map's half (left) and the plots' half (right) of a viewer screenshot."""
    h, w = img.shape[:2]
    return img[: int(0.7 * h), : w // 2], img[int(0.05 * h): int(0.75 * h), w // 2:].astype(int)


def _path_pixels(img: np.ndarray) -> int:
    return _near(_regions(img)[0], PATH_RGB)


def _curve_pixels(img: np.ndarray) -> int:
    right = _regions(img)[1]
    return int(((right.max(-1) - right.min(-1)) > 60).sum())


def _drawn(img: np.ndarray) -> bool:
    return _path_pixels(img) > 200 and _curve_pixels(img) > 2000


def _screenshot_when_drawn(url: str, shot: str, profile, deadline_s: float = 180.0) -> np.ndarray:
    """Open `url` in headless Chromium (Selenium over Debian's chromedriver) and take screenshots until the page
    shows the map's path and the plots' curves in full (the viewer's WebAssembly bundle takes a while to compile
    in software GL, and a busy machine draws a page in parts), or the deadline passes. Returns the last
    screenshot, also saved as `shot`."""
    import time

    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                 "--use-angle=swiftshader", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1600,1000",
                 f"--user-data-dir={profile}"):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    try:
        driver.set_window_size(1600, 1000)
        driver.get(url)
        end = time.monotonic() + deadline_s
        while True:
            time.sleep(3)
            driver.save_screenshot(shot)
            img = np.asarray(Image.open(shot).convert("RGB"))
            if _drawn(img) or time.monotonic() > end:
                return img
    finally:
        driver.quit()


def test_the_web_viewer_shows_the_map_and_curves_of_a_tiny_run(tmp_path):
    viewer = start_viewer()
    try:
        cfg = apply_overrides(preset("tiny"), ["stages.explore_updates=3", "stages.navigate_updates=2"])
        run_debug(cfg, 1, str(tmp_path / "run"), n_actors=1, progress=False, quiet=True, rerun=viewer.grpc_url)
        shot = os.path.join(ROOT, "out", "browser", "dashboard.png")
        os.makedirs(os.path.dirname(shot), exist_ok=True)
        img = _screenshot_when_drawn(viewer.web_url, shot, tmp_path / "profile")
    finally:
        viewer.close()
    assert img.shape[1] == 1600 and img.std() > 10, "a blank page"
    assert _path_pixels(img) > 200, f"no agent path on the map ({_path_pixels(img)} pixels; seen: 1765)"
    coloured = _curve_pixels(img)
    assert coloured > 2000, f"no curves in the plots ({coloured} coloured pixels; seen: 4946)"
