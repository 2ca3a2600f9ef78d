"""The default views in the real Rerun web viewer, rendered by headless Chromium (software
WebGL), with a screenshot checked for what each view must show. Skipped where Chromium or
Playwright is missing (``make screenshot`` installs both), but never in CI, whose
``.ci/run`` installs Chromium."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

playwright = pytest.importorskip('playwright.sync_api')
CHROMIUM = shutil.which('chromium') or shutil.which('chromium-browser')
# skipped on a developer's machine without Chromium, never in CI: .ci/run installs it
pytestmark = pytest.mark.skipif(CHROMIUM is None and not os.environ.get('CI'),
                                reason='no Chromium on this machine (make screenshot)')

from rocking_monitor.io.replay import run_replay  # noqa: E402
from rocking_monitor.viz.recording import replay_to_rrd  # noqa: E402
from rocking_monitor.viz.rerun_log import RISK_COLOURS  # noqa: E402
from tests.viz.test_rerun_views import _flat, _harmonic_bag  # noqa: E402

WIDTH, HEIGHT = 1280, 800  # a laptop's screen: the views' names and events must fit here


def _free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _pixels_near(img, colour, tol=12):
    return int(np.count_nonzero(np.all(np.abs(img[..., :3].astype(int) - colour) <= tol,
                                       axis=-1)))


def test_default_views_render_in_the_web_viewer(tmp_path):
    from PIL import Image
    assert CHROMIUM is not None, 'CI runs this test: .ci/run must install chromium'
    _, _, bag = _harmonic_bag(tmp_path, rate=100.0, seconds=8.0)
    rrd = replay_to_rrd(run_replay(bag, _flat()), tmp_path / 'views.rrd', draw_rate=10.0)
    web, grpc = _free_port(), _free_port()
    server = subprocess.Popen([sys.executable, '-m', 'rerun', '--serve-web',
                               '--web-viewer-port', str(web), '--port', str(grpc), str(rrd)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)  # the wrapper starts the viewer binary
    shot = tmp_path / 'views.png'
    keep = os.environ.get('ROCKING_SCREENSHOT')  # where to keep a copy for people
    try:
        with playwright.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=[
                '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                '--ignore-gpu-blocklist'])
            page = browser.new_page(viewport={'width': WIDTH, 'height': HEIGHT})
            deadline = time.monotonic() + 90
            while True:
                try:
                    page.goto(f'http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A'
                              f'{grpc}%2Fproxy')
                    break
                except playwright.Error:
                    if time.monotonic() > deadline:
                        raise
                    time.sleep(0.5)
            found, previous = {}, None
            while time.monotonic() < deadline:
                time.sleep(3.0)
                page.screenshot(path=str(shot))
                img = np.asarray(Image.open(shot))
                found = {
                    # the block on the deck in its risk colour (rocking)
                    'block': _pixels_near(img, RISK_COLOURS[1]),
                    # the Poincare points, drawn light grey
                    'poincare': _pixels_near(img, (230, 230, 230), tol=6),
                }
                # done when everything is drawn and the picture no longer changes (loaded)
                if previous is not None and np.array_equal(img, previous) and \
                        all(v > 200 for v in found.values()):
                    break
                previous = img
            browser.close()
    finally:
        os.killpg(server.pid, signal.SIGTERM)  # the wrapper and the binary it started
        server.wait(timeout=20)
    if keep:
        shutil.copy(shot, keep)
    assert found['block'] > 200, found
    assert found['poincare'] > 200, found
    assert img.shape[:2] == (HEIGHT, WIDTH)
