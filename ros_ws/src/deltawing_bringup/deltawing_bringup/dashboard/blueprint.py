"""The dashboard's layout, in code: one blueprint for the live bridge and for bag2rrd.

Left: the plate (3-D mesh, deflection exaggerated, coloured by w/h; scan points coloured by rms)
over the rig status log. Middle: time series of the last seconds (gust angle, w/h and velocity at
the measurement point, vibrometer samples). Right: the spectra so far. Timeline: simulation time.
A run with the digital twin or the flutter-margin monitor gets tabs: that layout ("rig"), "twin"
and/or "flutter margin" (twin.py sends the blueprint again when their first message comes).
"""
import rerun as rr
import rerun.blueprint as rrb

from .colors import MEASURED
from .paths import LOGLOG_PATH, SIM_TIME, E, T
from .plots import WIDE_BOX
from .spectra import LOG_BOX

SERIES_WINDOW_S = 4.0   # time series show the last few seconds (the cursor follows a live run)


def _window():
    return rrb.VisibleTimeRange(SIM_TIME, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-SERIES_WINDOW_S),
                                end=rrb.TimeRangeBoundary.cursor_relative())


def _series(origin, name, y_range):
    """A time series view of the last seconds; y starts at y_range (stable while data streams in;
    zoom and pan still work)."""
    return rrb.TimeSeriesView(origin=origin, name=name, time_ranges=_window(),
                              axis_y=rrb.ScalarAxis(range=y_range, zoom_lock=False))


def _plot(path, name, box=LOG_BOX):
    """A 2-D view of a plots.py plot (frame and ticks included, margins for the tick labels)."""
    W, H = box
    return rrb.Spatial2DView(origin=path, name=name, background=[38, 42, 48],
                             visual_bounds=rrb.VisualBounds2D(x_range=[-0.16 * W, 1.04 * W],
                                                              y_range=[-1.06 * H, 0.22 * H]))


def twin_views() -> rrb.Container:
    """The "twin" tab: measured (blue) versus model (orange) on the same axes."""
    vib = rrb.TimeSeriesView(
        origin='/', contents=[E['vib'], T['model_vib']], name='LDV velocity: measured vs model [m/s]',
        time_ranges=_window(), axis_y=rrb.ScalarAxis(range=(-0.5, 0.5), zoom_lock=False),
        overrides={E['vib']: rr.SeriesLines.from_fields(colors=[MEASURED], names=['measured'])})
    series = [vib,
              rrb.TimeSeriesView(origin=T['rms'], name='record rms: measured vs model [m/s]'),
              rrb.TimeSeriesView(origin=T['rms_ratio'], name='rms ratio measured / model [1]'),
              rrb.TimeSeriesView(origin=T['agreement'], name='disagreement and bound [1] (x: warning)')]
    spectra = [_plot(T['psd'], 'latest record: PSD [(m/s)^2/Hz], measured vs model', WIDE_BOX),
               _plot(T['h1_mag'], 'latest record: |H1| gust -> velocity [(m/s)/rad]', WIDE_BOX),
               _plot(T['h1_phase'], 'latest record: phase of H1 [rad]', WIDE_BOX),
               _plot(T['coherence'], 'latest record: coherence [1]', WIDE_BOX)]
    return rrb.Horizontal(
        rrb.Vertical(*series, row_shares=[1.3, 1, 1, 1]),
        rrb.Vertical(*spectra),
        rrb.Vertical(rrb.TextDocumentView(origin=T['verdict'], name='twin verdict'),
                     rrb.TextLogView(origin=T['log'], name='twin warnings'),
                     rrb.TimeSeriesView(origin='/twin/series', contents=[T['model_w_over_h']],
                                        name='follower plant: w/h', time_ranges=_window()),
                     row_shares=[1.2, 1, 1]),
        column_shares=[2.0, 2.0, 1.2], name='twin')


def flutter_views() -> rrb.Container:
    """The "flutter margin" tab: the monitor's estimates versus airspeed and dynamic pressure."""
    return rrb.Horizontal(
        rrb.Vertical(_plot(T['fm_damping'], 'damping ratio vs airspeed [m/s] (bars: std; red: predicted flutter)'),
                     _plot(T['fm_frequency'], 'frequency [Hz] vs airspeed [m/s]')),
        rrb.Vertical(_plot(T['fm_margin'], 'margin F/F0 vs dynamic pressure [Pa] (grey: used; red: extrapolation)'),
                     rrb.TimeSeriesView(origin=T['fm_speed'], name='predicted flutter speed [m/s]'),
                     rrb.Horizontal(rrb.TimeSeriesView(origin=T['fm_series'], name='estimates vs time'),
                                    rrb.TextDocumentView(origin=T['fm_text'], name='latest estimate')),
                     row_shares=[2, 1, 1.2]),
        name='flutter margin')


def blueprint(exaggeration: float, twin: bool = False, flutter: bool = False, active: str | None = None
              ) -> rrb.Blueprint:
    """The layout; with twin / flutter the rig's layout becomes the first of tabs, the "twin" and
    "flutter margin" tabs after it (active: the one to show)."""
    series = [
        _series(E['gust'], 'gust angle [deg]', (-1.5, 1.5)),
        _series(E['w_over_h'], 'w/h at the measurement point', (-2.0, 2.0)),
        _series(E['w_dot'], 'plate velocity at the measurement point [m/s]', (-0.5, 0.5)),
        _series(E['vib'], 'vibrometer velocity [m/s]', (-0.5, 0.5)),
    ]
    spectra = [   # each PSD twice, as tabs: bars on linear axes, and log-log with labelled frequency ticks
        rrb.Tabs(rrb.BarChartView(origin=E[key], name=f'PSD {what} vs Hz'),
                 rrb.Spatial2DView(origin=f'{LOGLOG_PATH}/{name}', name=f'PSD {what}, log-log'))
        for key, name, what in (('psd_gust', 'gust', 'gust angle [deg^2/Hz]'), ('psd_w_over_h', 'w_over_h', 'w/h [1/Hz]'),
                                ('psd_vib', 'vib', 'vibrometer [(m/s)^2/Hz]'))
    ]
    plate = rrb.Spatial3DView(
        origin='/plate', name=f'plate: deflection x{exaggeration:g}, colour w/h; scan points: rms',
        background=[38, 42, 48],
        eye_controls=rrb.EyeControls3D(position=[0.6, -0.36, 0.34], look_target=[0.2, 0.19, 0.0],
                                       eye_up=[0.0, 0.0, 1.0]))
    rig = rrb.Horizontal(
        rrb.Vertical(plate, rrb.TextLogView(origin='/status', name='rig status'), row_shares=[3, 1]),
        rrb.Vertical(*series),
        rrb.Vertical(*spectra),
        column_shares=[2.2, 2.0, 1.4], name='rig' if twin or flutter else None)
    tabs = [rig] + ([twin_views()] if twin else []) + ([flutter_views()] if flutter else [])
    names = ['rig'] + (['twin'] if twin else []) + (['flutter'] if flutter else [])
    root = rig if len(tabs) == 1 else rrb.Tabs(*tabs, active_tab=names.index(active) if active in names else 0)
    return rrb.Blueprint(
        root,
        rrb.TimePanel(timeline=SIM_TIME, state='collapsed'),
        collapse_panels=True)
