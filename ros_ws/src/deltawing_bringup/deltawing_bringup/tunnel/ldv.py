"""A laser vibrometer channel into VibrometerRecords, through the vibrometer library itself.

The DAQ samples the LDV decoder's analog output far above the record rate; the records are made
exactly as the emulated instrument makes them (vibrometer.instrument.Vibrometer: the anti-alias
low-pass at the DAQ rate with the band rule vibrometer.antialias.daq_bandwidth_hz, the own 256 Hz
clock, the scan schedule; the twin's model vibrometer and rig calibrate predict them with the same
rule and filter, antialias.DaqRateSampler), with the measured velocity as
the one "mode" (mode value 1 at every scan point: the channel is the velocity wherever the head
is) and the gust probe as the reference channel. Lost samples (NaN) are never fed: the run of
samples after a loss is fed as the next stream piece, so the instrument invalidates the records
the loss touches and restarts its filter, as it does for a lost plant chunk.
"""
from __future__ import annotations

import numpy as np

from vibrometer.antialias import daq_bandwidth_hz
from vibrometer.config import load_config
from vibrometer.instrument import InstrumentSettings, Vibrometer
from vibrometer.scan import ScanPoint, ScanSchedule, points_from_xy


def scan_points(channel):
    """ScanPoints of the channel's fixed point or schedule, with the map's ids (ValueError if off the plate)."""
    pts = channel.scan_points()
    found = points_from_xy([(x, y) for _, x, y in pts])
    return [ScanPoint(p.index, pid, p.x_m, p.y_m, p.direction) for p, (pid, _, _) in zip(found, pts)]


class LdvRecords:
    def __init__(self, channel, records: dict):
        inst = load_config()['instrument']   # the instrument's filter and its sources (vibrometer.yaml)
        sched = channel.schedule or {}
        dwell = int(sched.get('dwell_samples', records['samples_per_record']))
        full_scale = abs(channel.full_scale_v * channel.scale * channel.si_factor)
        self.settings = InstrumentSettings(
            sample_rate_hz=records['sample_rate_hz'], samples_per_record=dwell,
            bandwidth_hz=daq_bandwidth_hz(inst['bandwidth_hz'], records['sample_rate_hz']),
            ripple_db=inst['ripple_db'], attenuation_db=inst['attenuation_db'],
            velocity_range_mps=max(full_scale, 1e-12), noise_std_mps=0.0, dropout_probability=0.0,
            invalid_dropout_fraction=inst['invalid_dropout_fraction'], seed=0)
        points = scan_points(channel)
        self.schedule = ScanSchedule.from_seconds(points, self.settings.sample_rate_hz, dwell,
                                                  float(sched.get('move_time_s', 0.0)),
                                                  float(sched.get('start_time_s', 0.0)), cycles=None)
        # the channel already is the velocity along the beam: the instrument's beam projection
        # (W x direction . e_z) must give it back unscaled, so the one mode value is 1 / (d . e_z)
        self.instrument = Vibrometer(self.settings, self.schedule,
                                     np.array([[1.0 / p.normal_gain] for p in points]))
        self.channel = channel

    def feed(self, first_index: int, daq_rate_hz: float, velocity_mps, reference_rad=None):
        """Samples first_index.. of the DAQ stream; the records they complete."""
        v = np.asarray(velocity_mps, float)
        ref = np.zeros(v.size) if reference_rad is None else np.asarray(reference_rad, float)
        good = np.isfinite(v) & np.isfinite(ref)
        done = []
        for lo, hi in _runs(good):
            k = first_index + lo
            done += self.instrument.feed(k, k / daq_rate_hz, 1.0 / daq_rate_hz, v[lo:hi, None], ref[lo:hi])
        return done


def _runs(mask):
    """[(start, stop)] of the runs of True in mask."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2]))
