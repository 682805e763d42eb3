"""The dashboard's layout, in code: one blueprint for the live bridge and for bag2rrd.

Left: the plate (3-D mesh, deflection exaggerated, coloured by w/h; scan points coloured by rms)
over the rig status log. Middle: time series of the last seconds (gust angle, w/h and velocity at
the measurement point, vibrometer samples). Right: the spectra so far. Timeline: simulation time.
"""
import rerun.blueprint as rrb

from .paths import LOGLOG_PATH, SIM_TIME, E

SERIES_WINDOW_S = 4.0   # time series show the last few seconds (the cursor follows a live run)


def _window():
    return rrb.VisibleTimeRange(SIM_TIME, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-SERIES_WINDOW_S),
                                end=rrb.TimeRangeBoundary.cursor_relative())


def _series(origin, name, y_range):
    """A time series view of the last seconds; y starts at y_range (stable while data streams in;
    zoom and pan still work)."""
    return rrb.TimeSeriesView(origin=origin, name=name, time_ranges=_window(),
                              axis_y=rrb.ScalarAxis(range=y_range, zoom_lock=False))


def blueprint(exaggeration: float) -> rrb.Blueprint:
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
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(plate, rrb.TextLogView(origin='/status', name='rig status'), row_shares=[3, 1]),
            rrb.Vertical(*series),
            rrb.Vertical(*spectra),
            column_shares=[2.2, 2.0, 1.4]),
        rrb.TimePanel(timeline=SIM_TIME, state='collapsed'),
        collapse_panels=True)
