"""A headless Chromium driven through WebDriver, for the viewer's tests, benchmark and
screenshots (the `view` extra: selenium; the browser: Debian's chromium and chromium-driver).

The browser and its driver are found on the machine, never downloaded: selenium is given
the driver's path, so its own driver manager is not consulted.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

BROWSERS = ("chromium", "chromium-browser", "google-chrome")
DRIVERS = ("chromedriver",)
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-default-apps", "--disable-extensions", "--hide-scrollbars",
         "--force-color-profile=srgb")


def _which(names) -> str | None:
    for n in names:
        path = shutil.which(n)
        if path:
            return path
    return None


def missing() -> str | None:
    """Why no browser can be driven here, or None when one can."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[view]')"
    if not _which(BROWSERS):
        return "no Chromium (apt-get install chromium chromium-driver)"
    if not _which(DRIVERS):
        return "no chromedriver (apt-get install chromium-driver)"
    return None


@contextmanager
def chromium(width: int = 1400, height: int = 900, scale: float = 1.0) -> Iterator:
    """A fresh headless Chromium (its own profile folder, removed afterwards)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    why, browser = missing(), _which(BROWSERS)
    if why or browser is None:  # missing() says why when there is no browser
        raise RuntimeError(why)
    profile = tempfile.mkdtemp(prefix="hsl-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--user-data-dir={profile}")
    opts.add_argument(f"--window-size={width},{height}")
    opts.add_argument(f"--force-device-scale-factor={scale}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(_which(DRIVERS), log_output=os.devnull)
    driver = webdriver.Chrome(service=service, options=opts)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def open_page(driver, path: str | Path, timeout: float = 20.0) -> None:
    """Load a page file and wait until the viewer has drawn it."""
    from selenium.webdriver.support.ui import WebDriverWait
    driver.get(Path(path).resolve().as_uri())
    WebDriverWait(driver, timeout).until(
        lambda d: d.execute_script("return document.body && document.body.dataset.ready"))


def console_errors(driver) -> list[str]:
    """Messages the page logged at error level (and uncaught exceptions) since the last call."""
    return [e["message"] for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
