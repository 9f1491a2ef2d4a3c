"""What the test environment has: skip locally when a piece is missing, fail under ``.ci/run``.

``.ci/run`` installs everything the suite uses (Debian's chromium and chromium-driver; its Linux
runner has /proc and /dev/full) and sets ``LINERR_TEST_STRICT=1``, so there a missing piece is a
failure: no test can pass CI by being skipped.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = Path("/usr/bin/chromium")
"""Debian's chromium."""

CHROMEDRIVER = Path(shutil.which("chromedriver") or "/usr/bin/chromedriver")
"""Debian's chromium-driver."""


def needs(available: bool, what: str) -> None:
    """Skip (or, with ``LINERR_TEST_STRICT=1``, fail) unless ``available``."""
    if available:
        return
    if os.environ.get("LINERR_TEST_STRICT") == "1":
        pytest.fail(f"needs {what} (LINERR_TEST_STRICT=1: .ci/run installs it)")
    pytest.skip(f"needs {what}")


def needs_chromium() -> None:
    """Skip / fail without Debian's chromium."""
    needs(CHROMIUM.exists(), "Debian's chromium (/usr/bin/chromium)")


@contextmanager
def headless_chromium(width: int, height: int) -> Iterator[Any]:
    """A selenium driver of headless Debian chromium at ``width`` x ``height`` CSS px."""
    needs(CHROMIUM.exists() and CHROMEDRIVER.exists(), "Debian's chromium and chromium-driver")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        f"--window-size={width},{height}",
    ):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
    try:
        yield driver
    finally:
        driver.quit()
