"""``icsus explore`` in a real browser: Playwright drives the system Chromium against the served
page, moves a slider and sees the mode table and a figure follow.

Needs Chromium at ``/usr/bin/chromium`` (Debian: ``apt-get install chromium``; or set
``ICSUS_CHROMIUM``) and the ``playwright`` package; never Playwright's own browser download.
Skipped, with the reason, where either is missing. ``make test-browser`` runs this file alone.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CHROMIUM = os.environ.get("ICSUS_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
LOAD_S = 300  # kernel start, imports and the first analysis, on a loaded 2-core machine

pytestmark = pytest.mark.slow


def _server(tmp_path: Path, *args: str):
    """Start ``icsus explore`` in its own session; returns (process, url)."""
    log = open(tmp_path / "server.log", "w")  # noqa: SIM115 - closed by the caller's finalizer
    proc = subprocess.Popen(
        [sys.executable, "-m", "icsus", "explore", *args],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=log,
        text=True,
        start_new_session=True,
    )
    line = proc.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        proc.kill()
        pytest.fail(f"icsus explore printed {line!r}; log: {(tmp_path / 'server.log').read_text()}")
    return proc, log, m.group(0)


def _stop(proc, log) -> None:
    """Stop the server as Ctrl-C would, then make sure its whole session is gone."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the session this test started, nothing else
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)
    log.close()


@pytest.fixture
def browser_page(tmp_path):
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api")
    pytest.importorskip("voila")
    with sync_api.sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path / "chromium-profile"),  # a fresh user-data-dir
            executable_path=CHROMIUM,
            args=ARGS,
            headless=True,
            viewport={"width": 1500, "height": 1300},
        )
        try:
            yield ctx.new_page()
        finally:
            ctx.close()


def _first_wn(page) -> str:
    return page.inner_text(".icsus-mode-table tr:nth-child(2) td.wn")


def test_page_loads_a_slider_moves_and_the_numbers_follow(browser_page, tmp_path, capsys):
    from icsus.cli import main

    bike = tmp_path / "bike.toml"
    assert main(["params", "new", str(bike), "--from", "sport", "--set", "m=230"]) == 0
    capsys.readouterr()
    proc, log, url = _server(tmp_path, "--params", str(bike), "--model", "conventional")
    try:
        page = browser_page
        page.goto(url, timeout=LOAD_S * 1000)
        page.wait_for_selector(".icsus-mode-table", timeout=LOAD_S * 1000)
        assert "valid set" in page.inner_text(".icsus-status")
        title = page.inner_text("h3")
        assert "conventional" in title and str(bike) in title
        wn0 = _first_wn(page)
        svg0 = page.inner_html(".icsus-responses")
        page.screenshot(path=str(tmp_path / "before.png"), full_page=True)

        # the springs group opens first; drag the k1 slider's handle to the right
        handle = page.locator(".icsus-slider-k1 .noUi-handle")
        if not handle.is_visible():
            page.get_by_text("springs and dampers (wheel rates)").click()
        handle.wait_for(state="visible", timeout=30_000)
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + 60, y, steps=8)
        page.mouse.up()
        page.wait_for_function(
            "w => document.querySelector('.icsus-mode-table tr:nth-child(2) td.wn').innerText != w",
            arg=wn0,
            timeout=120_000,
        )
        wn1 = _first_wn(page)
        assert float(wn1) > float(wn0)  # a stiffer front spring raises the lowest mode
        deadline = time.time() + 60
        while page.inner_html(".icsus-responses") == svg0 and time.time() < deadline:
            time.sleep(0.5)
        assert page.inner_html(".icsus-responses") != svg0
        page.screenshot(path=str(tmp_path / "after.png"), full_page=True)
        shot = os.environ.get("ICSUS_BROWSER_SHOT")  # to look at the page as a person would
        if shot:
            shutil.copy(tmp_path / "after.png", shot)

        # the page's numbers are those of the programmatic API at the slider's new value
        k1 = float(page.inner_text(".icsus-slider-k1 .widget-readout"))
        import icsus

        ps = icsus.load_params(bike).with_values(k1=k1)
        want = icsus.modal_analysis("conventional", ps).modes[0].wn_hz
        assert abs(float(wn1) - want) <= 6e-5 * want  # the readout shows 6 digits of k1
    finally:
        _stop(proc, log)
    assert proc.returncode is not None


def test_bad_params_are_one_line_before_any_server(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "icsus", "explore", "--params", "no-such-set"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "not a built-in set" in r.stderr
    assert "serving" not in r.stdout
