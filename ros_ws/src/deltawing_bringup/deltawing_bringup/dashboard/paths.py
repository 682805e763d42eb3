"""Entity paths and the timeline of the dashboard (the .rrd's schema; tests read these back)."""
SIM_TIME = 'sim_time'   # duration timeline: simulation time of the rig [s]
LOGLOG_PATH = '/spectra_loglog'   # log-log PSDs: <name>/psd (line) and <name>/ticks (labelled Hz, decades)

E = {
    'gust': '/series/gust/angle_deg',                 # gust angle at the reference station [deg]
    'w_over_h': '/series/plate/w_over_h',             # deflection / thickness at the measurement point [1]
    'w_dot': '/series/plate/w_dot_mps',               # plate velocity at the measurement point [m/s]
    'vib': '/series/vibrometer/velocity_mps',         # vibrometer samples [m/s]
    'scan_rms': '/series/vibrometer/rms_mps',         # /<point id>: rms per scan point [m/s]
    'mesh': '/plate/mesh',                            # deformed plate, colour w/h
    'scan_points': '/plate/scan_points',              # scan points, colour rms
    'measurement_point': '/plate/measurement_point',
    'psd_gust': '/spectra/gust_angle',                # Welch PSD [deg^2/Hz]
    'psd_w_over_h': '/spectra/w_over_h',              # Welch PSD [1/Hz]
    'psd_vib': '/spectra/vibrometer',                 # Welch PSD [(m/s)^2/Hz]
    'status': '/status',                              # /<node>: RigStatus changes as text log
}

#: The digital twin and the flutter-margin monitor (twin.py; the "twin" and "flutter margin" tabs).
#: 2-D plots (plots.py: Rerun's plot views have time on x) are <plot>/{measured,model,...} lines
#: with <plot>/ticks (labelled) and <plot>/frame.
T = {
    'model_vib': '/twin/series/model_velocity_mps',   # model vibrometer samples [m/s] (measured: E['vib'])
    'model_w_over_h': '/twin/series/model_w_over_h',  # follower plant: w/h at its measurement point [1]
    'model_w_dot': '/twin/series/model_w_dot_mps',    # follower plant: plate velocity there [m/s]
    'model_airspeed': '/twin/series/model_airspeed_mps',   # the airspeed the follower runs at [m/s]
    'rms': '/twin/rms',                               # /measured, /model: rms of each record [m/s]
    'rms_ratio': '/twin/rms_ratio',                   # measured / model rms per record [1]
    'agreement': '/twin/agreement',                   # /disagreement, /bound [1]; /warning: markers
    'verdict': '/twin/verdict',                       # TextDocument: the latest residual in words
    'log': '/twin/log',                               # TextLog: warning raised / cleared
    'psd': '/twin/psd',                               # 2-D: latest record's PSDs, log-log
    'h1_mag': '/twin/h1_magnitude',                   # 2-D: |H1| gust -> velocity, log-log
    'h1_phase': '/twin/h1_phase',                     # 2-D: phase of H1 [rad], log f
    'coherence': '/twin/coherence',                   # 2-D: coherence [1], log f
    'fm_damping': '/flutter/damping_vs_airspeed',     # 2-D: zeta of the two modes +- std vs U
    'fm_frequency': '/flutter/frequency_vs_airspeed',  # 2-D: f of the two modes +- std vs U
    'fm_margin': '/flutter/margin_vs_dynamic_pressure',   # 2-D: F / F0 vs q, with the flutter q
    'fm_speed': '/flutter/predicted_speed_mps',       # /estimate, /low, /high [m/s] vs time
    'fm_series': '/flutter/series',                   # /damping_<k>, /frequency_<k>, /margin_normalised
    'fm_text': '/flutter/estimate',                   # TextDocument: the latest estimate in words
}
