"""The flutter margin of a recorded run, for `rig report` (issue 17, item 5): recomputed from the
bag's /vibrometer/records and /gust with twin/flutter_margin.py (each airspeed's last whole
window, the monitor's defaults or the run's flutter_monitor parameters), beside the last
/flutter_margin message the live monitor published; and the figure flutter_margin.png."""
from __future__ import annotations

import math

import numpy as np

from deltawing_contract.stamps import seconds

from .flutter_margin import AIRSPEED_STEP_MPS, FlutterMonitor, count_airspeeds, dynamic_pressure

#: flutter_monitor parameters the recomputation takes from the bag's custom data when recorded.
_KEYS = ('window_s', 'settle_s', 'band_hz', 'air_density_kg_m3', 'nperseg', 'airspeed_step_mps', 'scan_point_id')
_CUSTOM_KEY = 'parameters.flutter_monitor'   # the launcher's recorder: a YAML flow mapping


def _finite(x):
    return float(x) if x is not None and math.isfinite(float(x)) else None


def _speed(x):
    """JSON-safe speed: inf and NaN as None (null)."""
    return _finite(x)


def _run_parameters(contents) -> tuple:
    """(the run's flutter_monitor parameters the recomputation uses, warnings): from the bag's
    custom data `parameters.flutter_monitor`; a malformed entry gives the defaults and a warning."""
    import yaml
    from deltawing_contract.parameters import ParameterError, check
    text = (contents.custom_data or {}).get(_CUSTOM_KEY)
    if not text:
        return {}, []
    try:
        p = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        return {}, [f'custom data {_CUSTOM_KEY} is not YAML ({type(exc).__name__}); monitor defaults used']
    if p is None:
        return {}, []
    if not isinstance(p, dict):
        return {}, [f'custom data {_CUSTOM_KEY} is not a mapping: {text[:80]!r}; monitor defaults used']
    try:
        checked = check('flutter_monitor', p)
    except ParameterError as exc:
        return {}, [f'custom data {_CUSTOM_KEY}: {exc}; monitor defaults used']
    return {k: checked[k] for k in _KEYS if k in p}, []


def _recompute(contents, params):
    """A FlutterMonitor fed with the bag's records and gust in stream-time order; its last estimate."""
    from deltawing_contract.stamps import seconds
    mon = FlutterMonitor(**params)
    refused = 0
    events = []
    for _, m in contents.decoded('/gust'):
        t0 = seconds(m.header.stamp)
        events.append((t0, 0, m))
    for _, m in contents.decoded('/vibrometer/records'):
        if m.status == 0:
            events.append((seconds(m.header.stamp), 1, m))
    events.sort(key=lambda e: (e[0], e[1]))
    t_last = None
    for t0, kind, m in events:
        if kind == 0:
            if len(m.angle_rad):
                refused += bool(mon.add_gust_chunk(t0, m.airspeed_mps, len(m.angle_rad), m.sample_rate_hz))
        else:
            if mon.add_record(t0, m.first_sample_index, m.sample_rate_hz, m.velocity_mps, m.reference_angle_rad,
                              m.scan_point_id or str(m.scan_point_index)):
                refused += 1
            else:
                t_last = t0 + len(m.velocity_mps) / m.sample_rate_hz
    mon.refused = refused
    if t_last is None or not mon.segments:
        return mon, None
    mon.t_known = max(mon.t_known, t_last)
    return mon, mon.estimate(t_last)


def _live(contents):
    msgs = contents.decoded('/flutter_margin')
    if not msgs:
        return None
    m = msgs[-1][1]
    return {'airspeed_mps': float(m.airspeed_mps), 'valid': bool(m.valid), 'reason': m.reason,
            'frequency_hz': [float(v) for v in m.frequency_hz], 'damping_ratio': [float(v) for v in m.damping_ratio],
            'margin': _finite(m.margin), 'predicted_flutter_speed_mps': _finite(m.predicted_flutter_speed_mps),
            'interval_mps': [_finite(m.predicted_flutter_speed_low_mps), _finite(m.predicted_flutter_speed_high_mps)],
            'speeds_used_mps': [float(v) for v in m.speeds_used_mps], 'n_messages': len(msgs)}


def flutter_margin_summary(bag_path) -> dict | None:
    """{predicted_flutter_speed_mps, interval_mps, speeds_used_mps, per_speed, live_last} of a bag
    with vibrometer records and a gust stream at two airspeeds or more (or a monitor's /flutter_margin);
    None otherwise."""
    from ..bag.contents import load
    contents = load(bag_path, topics=['/vibrometer/records', '/gust', '/flutter_margin'], require_messages=False)
    if not contents.decoded('/vibrometer/records') or not contents.decoded('/gust'):
        return None
    params, warnings = _run_parameters(contents)
    chunks = [(seconds(m.header.stamp), float(m.airspeed_mps), seconds(m.header.stamp) + len(m.angle_rad) / m.sample_rate_hz)
              for _, m in contents.decoded('/gust')
              if len(m.angle_rad) and math.isfinite(m.sample_rate_hz) and m.sample_rate_hz > 0]
    n_speeds = count_airspeeds(chunks, params.get('airspeed_step_mps', AIRSPEED_STEP_MPS), params.get('settle_s', 2.0))
    if not contents.decoded('/flutter_margin') and n_speeds < 2:
        return None   # one airspeed and no monitor: nothing to extrapolate (and a report stays quick)
    mon, last = _recompute(contents, params)
    if last is None:
        return None
    if mon.refused:
        warnings.append(f'{mon.refused} malformed records or gust chunks refused by the recomputation')
    return {'predicted_flutter_speed_mps': _speed(last.predicted_flutter_speed_mps),
            'interval_mps': [_speed(last.predicted_flutter_speed_low_mps), _speed(last.predicted_flutter_speed_high_mps)],
            'interval_note': 'null: inf (no zero ahead) or none' if not all(
                map(math.isfinite, (last.predicted_flutter_speed_low_mps, last.predicted_flutter_speed_high_mps))) else '',
            'reason': last.reason,
            'speeds_used_mps': [float(v) for v in last.speeds_used_mps], 'parameters': params, 'warnings': warnings,
            'per_speed': mon.per_speed(), 'air_density_kg_m3': mon.rho, 'live_last': _live(contents)}


def write_flutter_margin_png(summary: dict, out_dir) -> str | None:
    """flutter_margin.png: damping and frequency versus airspeed, F versus q with the fit and the
    predicted flutter point. Returns the path (None without per-speed data)."""
    from pathlib import Path
    rows = (summary or {}).get('per_speed') or []
    if not rows:
        return None
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rho = summary.get('air_density_kg_m3', 1.225)
    U = np.array([r['airspeed_mps'] for r in rows])
    f = np.array([r['frequency_hz'] for r in rows])
    z = np.array([r['damping_ratio'] for r in rows])
    fsd = np.array([r['frequency_std_hz'] for r in rows])
    zsd = np.array([r['damping_ratio_std'] for r in rows])
    F = np.array([r['margin'] for r in rows])
    Fsd = np.array([r['margin_std'] for r in rows])
    q = dynamic_pressure(U, rho)
    fig, ax = plt.subplots(3, 1, figsize=(6, 9))
    for k in range(2):
        ax[0].errorbar(U, z[:, k], zsd[:, k], marker='o', capsize=3, label=f'mode {k + 1}')
        ax[1].errorbar(U, f[:, k], fsd[:, k], marker='o', capsize=3)
    ax[0].set_ylabel('damping ratio')
    ax[0].legend()
    ax[1].set_ylabel('frequency (Hz)')
    ax[1].set_xlabel('airspeed (m/s)')
    ax[2].errorbar(q, F, Fsd, fmt='o', capsize=3, label='Zimmerman-Weissenburger F')
    uf = summary.get('predicted_flutter_speed_mps')
    if len(q) >= 2:
        c = np.polyfit(q, F, 2 if len(q) >= 3 else 1)
        q_hi = dynamic_pressure(uf, rho) if uf else q.max() * 1.3
        qq = np.linspace(0.0, 1.05 * q_hi, 200)
        ax[2].plot(qq, np.polyval(c, qq), 'k--', lw=0.8, label='fit')
    if uf:
        qf = dynamic_pressure(uf, rho)
        lo, hi = summary.get('interval_mps') or [None, None]
        if lo and hi:
            ax[2].axvspan(dynamic_pressure(lo, rho), dynamic_pressure(hi, rho), color='r', alpha=0.15)
        ax[2].plot([qf], [0.0], 'r*', ms=12, label=f'predicted U_F = {uf:.2f} m/s')
    ax[2].axhline(0, color='k', lw=0.5)
    ax[2].set_xlabel('dynamic pressure q (Pa)')
    ax[2].set_ylabel('F (rad^4/s^4)')
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    path = Path(out_dir) / 'flutter_margin.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
