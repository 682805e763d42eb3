"""The keys of config/plant.yaml: type, range, unit and meaning of each (read strictly, no ROS).

``plant.plant.load_config`` reads the file with ``deltawing_contract.settings`` against
``PLANT_YAML``: an unknown key, a wrong type or an out-of-range value is refused naming the file,
the line and the key. The values and their sources live in plant.yaml only; nothing here is a
default (every key of the shipped file is required; an overlay file given with ``--config`` may
name only some). The analyses' command-line options take their defaults and their help from here.
"""
from __future__ import annotations

from deltawing_contract.limits import MAX_AIRSPEED_MPS
from deltawing_contract.settings import (Bool, Choice, Float, FloatList, Int, Schema,
                                         grid_triple)

from ..aero.loads import LOAD_POINTS

#: Largest gust angle the gust sources accept (gust_generator.validation: small-angle limit).
_MAX_GUST_DEG = 10.0


def _speed(help_text: str) -> Float:
    return Float(min=0.0, min_exclusive=True, max=MAX_AIRSPEED_MPS, unit='m/s', help=help_text)


def _speed_grid(help_text: str) -> FloatList:
    return FloatList(length=3, min=0.0, max=MAX_AIRSPEED_MPS, check=grid_triple, unit='m/s',
                     help=help_text)


def _freq_grid(help_text: str) -> FloatList:
    return FloatList(length=3, min=0.0, check=grid_triple, unit='Hz', help=help_text)


def _positive(unit: str, help_text: str) -> Float:
    return Float(min=0.0, min_exclusive=True, unit=unit, help=help_text)


def _window_within(window: str, duration: str):
    """Cross-field rule: the analysed window lies inside the run."""
    def check(section: dict):
        if section[window] > section[duration]:
            return window, (f'must be <= {duration} = {section[duration]:g} s, '
                            f'got {section[window]:g} s')
        return None
    return check


def _low_below_high(section: dict):
    if section['sweep_f_low_hz'] >= section['sweep_f_high_hz']:
        return 'sweep_f_high_hz', (f"must be > sweep_f_low_hz = {section['sweep_f_low_hz']:g} Hz, "
                                   f"got {section['sweep_f_high_hz']:g} Hz")
    return None


def _same_lengths(section: dict):
    """The paper's LCO gust cases: one amplitude and one duration per frequency."""
    if 'paper_lco_gust_freqs_hz' not in section:
        return None
    n = len(section['paper_lco_gust_freqs_hz'])
    for key in ('paper_lco_gust_amplitudes_deg', 'paper_lco_gust_durations_s'):
        if len(section[key]) != n:
            return key, (f'must have one value per paper_lco_gust_freqs_hz ({n}), '
                         f'got {len(section[key])}')
    return None


PLANT_SECTION = Schema({
    'air_density_kg_m3': _positive('kg/m^3', 'air density rho_inf'),
    'form': Choice(('rom', 'full'), help="aerodynamics: 'rom' (R_a modes + static correction) "
                   "or 'full' (every vortex)"),
    'rom_modes': Int(min=1, help='retained aerodynamic modes R_a of the ROM'),
    'load_point': Choice(LOAD_POINTS, help="where each box's pressure acts (aero.loads): "
                         "'split' (KJ at the vortex, d(phi)/dt at the collocation point), or both "
                         "at 'vortex', 'collocation' or 'centre'; docs/plant.md 'Load point'"),
    'nonlinear': Bool(help='von Karman cubic force F_N on (false: linear, F_N = 0)'),
    'inplane_option': Choice(('modes', 'exact'), help="in-plane model of the von Karman force: "
                             "'modes' (m_xy in-plane modes) or 'exact' (full condensation)"),
    'divergence_bound_w_over_h': _positive('w/h', 'a run stops with a reason beyond this |w/h|'),
    'newton_tol': _positive('', 'Newton step tolerance, relative to the thickness-scaled '
                            'coordinate'),
    'max_newton': Int(min=1, help='Newton iterations per step before the run stops'),
    # calibration knobs (analyses/calibrate.py, docs/plant.md "Calibration"): not physics
    'damping_ratio': Float(min=0.0, max=1.0, max_exclusive=True, optional=True, unit='',
                           help='modal damping ratio of every mode (null: structure.yaml '
                           'damping_ratio, the measured 0.04)'),
    'stiffening_scale': Float(min=0.0, unit='', help='multiplier of the von Karman cubic force '
                              'F_N (calibration knob; 1 = the model, 0 = linear)'),
    'gust_gain': Float(min=0.0, unit='', help='multiplier of the gust angle the plant is driven '
                       'by: the fraction of the probe gust reaching the wing (calibration knob)'),
})

ANALYSES_SECTION = Schema({
    'flutter_speeds_m_s': _speed_grid('V-g grid [start, stop, step] of the flutter search'),
    'lco_speed_m_s': _speed('airspeed of the limit-cycle run'),
    'lco_disturbance_w_over_h': Float(unit='w/h', help='initial q along mode 1, as w/h at the '
                                      'measurement point'),
    'lco_duration_s': _positive('s', 'length of the limit-cycle run'),
    'lco_window_s': _positive('s', 'last part of the run analysed'),
    'harmonic_speed_m_s': _speed('airspeed of the harmonic-gust and sweep runs'),
    'harmonic_amplitude_deg': Float(min=0.0, max=_MAX_GUST_DEG, unit='deg',
                                    help='gust amplitude g0'),
    'harmonic_freqs_hz': _freq_grid('gust frequencies [start, stop, step] stepped up then down '
                                    '(0 Hz, no gust, is skipped)'),
    'harmonic_settle_s': Float(min=0.0, unit='s', help='settling time at each frequency step'),
    'harmonic_measure_s': _positive('s', 'rms window after settling'),
    'sweep_duration_s': _positive('s', 'sweep time T'),
    'sweep_f_low_hz': Float(min=0.0, unit='Hz', help='low end of the sweep'),
    'sweep_f_high_hz': Float(min=0.0, unit='Hz', help='high end of the sweep'),
    'rms_freqs_hz': FloatList(min=0.0, min_length=1, unit='Hz',
                              help='gust frequencies of the rms map (0 = no gust, natural LCO)'),
    'rms_speeds_m_s': _speed_grid('airspeeds [start, stop, step] of the rms map'),
    'rms_duration_s': _positive('s', 'run length per (U, f)'),
    'rms_window_s': _positive('s', 'last part of each run analysed'),
    # ./rig paper (analyses/paper.py): the figure cases beyond the sections above
    'paper_fft_freqs_hz': FloatList(min=0.0, min_exclusive=True, min_length=1, unit='Hz',
                                    help='gust frequencies of the steady-response FFT figures'),
    'paper_fft_duration_s': _positive('s', 'run per FFT case (the FFT takes the second half)'),
    'paper_fft_max_hz': _positive('Hz', 'frequency axis of the FFT panels'),
    'paper_lco_gust_freqs_hz': FloatList(min=0.0, min_exclusive=True, min_length=1, unit='Hz',
                                         help='gust cases at the LCO speed'),
    'paper_lco_gust_amplitudes_deg': FloatList(min=0.0, max=_MAX_GUST_DEG, min_length=1,
                                               unit='deg', help='g0 of each LCO gust case'),
    'paper_lco_gust_durations_s': FloatList(min=0.0, min_exclusive=True, min_length=1, unit='s',
                                            help='run length of each LCO gust case'),
    'paper_lco_gust_window_s': _positive('s', 'rms window at the end of each LCO gust case'),
    # 44 m/s cases from the developed natural LCO
    'paper_44_lco_settle_s': Float(min=0.0, unit='s', help='unforced run from lco_disturbance_w_over_h '
                                   'before t = 0 of the 44 m/s cases'),
    'paper_44_gust_on_s': Float(min=0.0, unit='s', help='time at which the gust is switched on in the '
                                '44 m/s cases'),
    'paper_44_sweep_amplitudes_deg': FloatList(min=0.0, max=_MAX_GUST_DEG, min_length=1, unit='deg',
                                               help='g0 of the sweeps up and down at the LCO speed'),
    'paper_44_sweep_tail_s': Float(min=0.0, unit='s', help='run after the sweep ends'),
    'paper_44_harmonic_amplitudes_deg': FloatList(min=0.0, max=_MAX_GUST_DEG, min_length=1,
                                                  unit='deg', help='g0 of the stepped harmonic '
                                                  'responses at the LCO speed'),
    'paper_44_jump_fraction': Float(min=0.0, min_exclusive=True, max=1.0, unit='', help='|up - down| '
                                    'rms above this fraction of the branch peak marks two steady states'),
    'paper_44_lock_fraction': Float(min=0.0, min_exclusive=True, max=1.0, unit='', help='rms of the LCO '
                                    'part (what is not at the gust\'s odd harmonics) below this fraction '
                                    'of the natural LCO rms: LCO quenched'),
    'paper_44_fft_freqs_hz': FloatList(min=0.0, min_exclusive=True, min_length=1, unit='Hz',
                                       help='gust frequencies of the FFT figures at the LCO speed'),
    'paper_44_fft_amplitude_deg': Float(min=0.0, max=_MAX_GUST_DEG, unit='deg',
                                        help='g0 of the FFT cases at the LCO speed'),
    'paper_44_fft_run_s': _positive('s', 'run after the gust is switched on, per FFT case'),
    'paper_44_fft_window_s': _positive('s', 'last part of each FFT case analysed'),
    'paper_branch_amplitudes_deg': FloatList(min=0.0, max=_MAX_GUST_DEG, min_length=1, unit='deg',
                                             help='gust amplitudes of the branch-separation study'),
    'paper_branch_freqs_hz': _freq_grid('[start, stop, step] of the branch-separation study'),
    'paper_branch_settle_s': Float(min=0.0, unit='s', help='settling per step of the branch study'),
    'paper_quick_harmonic_step_hz': _positive('Hz', '--quick: harmonic frequency step'),
    'paper_quick_rms_speed_step_m_s': _positive('m/s', '--quick: rms-vs-speed speed step'),
    'paper_quick_branch_step_hz': _positive('Hz', '--quick: branch-study frequency step'),
}, checks=(_window_within('lco_window_s', 'lco_duration_s'),
           _window_within('rms_window_s', 'rms_duration_s'), _low_below_high, _same_lengths,
           _window_within('paper_44_fft_window_s', 'paper_44_fft_run_s')))

#: config/plant.yaml: the plant's options and the analyses' defaults.
PLANT_YAML = Schema({'plant': PLANT_SECTION, 'analyses': ANALYSES_SECTION})
