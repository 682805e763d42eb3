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
