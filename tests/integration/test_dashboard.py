"""The Rerun dashboard through a real run: the live bridge node in the launched graph (--dashboard),
its .rrd read back with rerun's dataframe API against the recorded bag, ./rig bag2rrd of the same
bag, the served web viewer in headless Chromium, and the bridge keeping up at real time.

One live run (RSC sweep at 20 m/s, 64-sample chunks, plant, vibrometer, recorder, bridge with
--dashboard serve and --dashboard FILE.rrd) feeds every test of this module.
"""
import os
import subprocess
import sys
import time

import numpy as np
import pytest
from scipy.signal import upfirdn, welch

from rigtest import chromium
from rigtest.dashboard import backlog, expected_series, free_port, read_bag, scenario
from rigtest.procs import stop
from rigtest.rig import TOP, rig
from rigtest.rrd import Rrd

LIVE_S = 20.0
SHOT_AFTER_S = 11.0   # viewer time before the screenshot, inside the live run
ARTIFACTS = os.path.join(TOP, 'out', 'test-artifacts')
SERIES = ('/series/plate/w_over_h', '/series/plate/w_dot_mps', '/series/gust/angle_deg',
          '/series/vibrometer/velocity_mps')
ENTITIES = {*SERIES, '/plate/mesh', '/plate/measurement_point', '/plate/scan_points', '/spectra/gust_angle',
            '/spectra/w_over_h', '/spectra/vibrometer', '/status/gust_generator', '/status/delta_wing_sim',
            '/status/vibrometer'}


def _wait_for_line(path, text, proc, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        if os.path.exists(path):
            for line in open(path):
                if text in line:
                    return line.split(text, 1)[1].strip()
        time.sleep(0.2)
    raise AssertionError(f'no {text!r} in {path}')


@pytest.fixture(scope='module')
def run(tmp_path_factory, ros_domain_id):
    from deltawing_bringup.ros_env import private_env
    env = private_env(ros_domain_id)
    tmp = tmp_path_factory.mktemp('dashboard')
    path = tmp / 'live.yaml'
    path.write_text(scenario(LIVE_S, free_port(), free_port()))
    bag, rrd, logs = tmp / 'bag', tmp / 'live.rrd', tmp / 'logs'
    p = rig(['launch', str(path), '--record', str(bag), '--dashboard', 'serve', '--dashboard', str(rrd),
             '--log-dir', str(logs)], env)
    shot = {}
    try:
        url = _wait_for_line(logs / 'rerun_bridge.log', '[rerun_bridge] web:', p, 60)
        os.makedirs(ARTIFACTS, exist_ok=True)
        if chromium.executable() is None:
            shot['error'] = 'no chromium on PATH: `make setup` as root installs it (apt-get install chromium)'
        else:
            _screenshot(url, tmp, shot)
        p.wait(timeout=LIVE_S + 120)
        out, err = p.communicate()
    finally:
        if p.poll() is None:
            stop(p)
    assert p.returncode == 0, out + err
    return {'bag': bag, 'rrd': rrd, 'msgs': read_bag(bag), 'shot': shot, 'env': env, 'tmp': tmp,
            'launch_out': out}


def _screenshot(url, tmp, shot):
    browser = chromium.Browser(log_path=str(tmp / 'chromium.log'))
    try:
        browser.goto(url)
        end = time.monotonic() + 60
        while time.monotonic() < end and not browser.evaluate('document.querySelectorAll("canvas").length'):
            time.sleep(0.5)        # the wasm viewer loads ...
        time.sleep(SHOT_AFTER_S)   # ... connects and draws (software WebGL)
        shot['title'] = browser.evaluate('document.title')
        shot['canvas'] = browser.evaluate(
            'JSON.stringify([...document.querySelectorAll("canvas")].map(c => [c.width, c.height]))')
        shot['png'] = browser.screenshot(os.path.join(ARTIFACTS, 'dashboard_live.png'))
    finally:
        browser.close()


def _check_against_bag(r, msgs):
    """Series equal the bag's, sample for sample; plate frames equal scipy's one-shot decimation of
    the bag's q; the final w/h spectrum equals scipy.signal.welch of the bag's whole w/h record."""
    from deltawing_bringup.dashboard.decimate import Decimator
    from deltawing_bringup.dashboard.logger import EXAGGERATION, MESH_FPS
    assert ENTITIES <= r.entities(), ENTITIES - r.entities()
    assert r.blueprints, 'no blueprint in the .rrd'
    ref = expected_series(msgs)
    for name in SERIES:
        t_ns, v = r.series(name)
        t_ref, v_ref = ref[name]
        assert v.size == v_ref.size > 0, (name, v.size, v_ref.size)
        assert np.array_equal(v, v_ref, equal_nan=True), name
        assert np.abs(t_ns - t_ref * 1e9).max() <= 2.0, name
    # plate: every frame the bag's q allows, each = (upfirdn(taps, q)[j] @ shapes) * exaggeration
    wing = [m for _, m in msgs['/wing_state']]
    shapes_msg = msgs['/mode_shapes'][0][1]
    shapes = np.asarray(shapes_msg.shapes).reshape(shapes_msg.n_modes, shapes_msg.n_points)
    q = np.concatenate([np.asarray(m.q).reshape(-1, m.n_modes) for m in wing])
    dt = wing[0].dt_s
    dec = Decimator(1.0 / dt, MESH_FPS)
    y = upfirdn(dec.taps, q, 1, dec.m, axis=0)
    js = np.arange(0, q.shape[0], dec.m)
    js = js[js >= dec.taps.size - 1]   # frames start once the filter is full
    t_mesh, pos = r.column('/plate/mesh', 'Mesh3D:vertex_positions')
    pos = [p for p in pos if p is not None]
    assert len(pos) == js.size, (len(pos), js.size)
    t0 = wing[0].header.stamp.sec + wing[0].header.stamp.nanosec * 1e-9
    assert np.abs(t_mesh - (t0 + (js - dec.delay) * dt) * 1e9).max() <= 2.0
    for k in (0, js.size // 2, js.size - 1):
        z = np.asarray(pos[k])[:, 2]
        z_ref = EXAGGERATION * (y[js[k] // dec.m] @ shapes)
        assert np.abs(z - z_ref).max() <= 1e-6 * np.abs(z_ref).max() + 1e-9, k
    # final spectrum of w/h: the whole record at once
    _, rows = r.tensors('/spectra/w_over_h', 'BarChart:values')
    _, freqs = r.tensors('/spectra/w_over_h', 'BarChart:abscissa')
    last, f_last = rows[-1], freqs[-1]
    f, p = welch(ref['/series/plate/w_over_h'][1], fs=1.0 / dt, nperseg=2048)
    keep = f <= 60.0
    assert np.allclose(f_last, f[keep]) and np.allclose(last, p[keep], rtol=1e-9, atol=0)
    # scan points: rms per point as the vibrometer reported it
    results = [m for _, m in msgs['/vibrometer/results']]
    _, rms = r.series(f'/series/vibrometer/rms_mps/{results[0].scan_point_id}')
    assert np.array_equal(rms, [m.rms_velocity_mps for m in results])


def test_bridge_rrd_equals_the_bag(run):
    """Reference: the bag the recorder wrote of the same run, read with rosbags (the bridge got its
    messages over DDS on its own): every gust, wing-state and vibrometer sample in the .rrd at its
    simulation time; plate frames equal to scipy.signal.upfirdn of the bag's whole q; the final
    spectrum equal to scipy.signal.welch of the whole record; the nodes' final states logged."""
    r = Rrd(run['rrd'])
    _check_against_bag(r, run['msgs'])
    _, text = r.column('/status/delta_wing_sim', 'TextLog:text')
    assert any('stream ended' in (t or [''])[0] for t in text), text


def test_bag2rrd_of_the_bag_equals_the_bag_and_the_live_view(run):
    """Reference: the bag (as above) and the live bridge's .rrd: the same library gives the same
    series and plate frames whether messages come over DDS or from the bag."""
    out = run['tmp'] / 'from_bag.rrd'
    p = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag2rrd', str(run['bag']), str(out)],
                       env=run['env'], capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    r, live = Rrd(out), Rrd(run['rrd'])
    _check_against_bag(r, run['msgs'])
    for name in SERIES:
        assert np.array_equal(r.series(name)[1], live.series(name)[1], equal_nan=True)
    a, b = r.column('/plate/mesh', 'Mesh3D:vertex_positions'), live.column('/plate/mesh', 'Mesh3D:vertex_positions')
    assert np.array_equal(a[0], b[0]) and a[1][-1] == b[1][-1]


def test_bag2rrd_bad_input_is_named(tmp_path, ros_env):
    """A missing bag (refused with the arguments) and a directory that is no bag (found reading
    it): bad input, exit 2, one line naming the path, no traceback."""
    for bag, code in ((tmp_path / 'nope', 2), (tmp_path, 2)):
        p = subprocess.run([sys.executable, '-m', 'deltawing_bringup.cli', 'bag2rrd', str(bag),
                            str(tmp_path / 'x.rrd')], env=ros_env, capture_output=True, text=True, timeout=60)
        assert p.returncode == code and str(bag) in p.stderr and 'Traceback' not in p.stderr, p.stderr
        assert len(p.stderr.splitlines()) == 1, p.stderr


def test_bridge_keeps_up_at_real_time(run):
    """Reference: the plant's own /wing_state sequence numbers in the bag. The live run (real time,
    12.4 chunks/s) with the bridge logging and a browser drawing: the bridge's backlog in chunks
    stays bounded and does not grow from the first third of the run to the last."""
    b = backlog(run['msgs'])
    assert len(b) >= 15, b
    lag = np.array([x for _, x in b])
    n = lag.size // 3
    assert lag.max() <= 40, b                       # ~3 s of data at most, ever (loaded CI cores)
    assert lag[-n:].mean() <= lag[:n].mean() + 4, b  # no growth
    seqs = [m.sequence for _, m in run['msgs']['/wing_state']]
    assert seqs == list(range(len(seqs)))


def test_served_web_viewer_shows_the_dashboard(run):
    """Headless Chromium (SwiftShader WebGL) on the bridge's served web viewer during the run: the
    viewer page with its canvas, and a screenshot that is not the loading screen (that one is a
    near-uniform dark page of ~10 KB with a few dozen colours). Kept in out/test-artifacts/."""
    from PIL import Image
    shot = run['shot']
    assert 'error' not in shot, shot.get('error')
    print(f"screenshot: {shot['png']}")
    assert shot['title'] == 'Rerun Viewer'
    canvases = __import__('json').loads(shot['canvas'])
    assert any(w >= 800 and h >= 500 for w, h in canvases), canvases
    img = Image.open(shot['png']).convert('RGB')
    assert img.size == (1600, 1000)
    colours = len(img.getcolors(maxcolors=1 << 20) or [])
    assert colours > 2000, colours
