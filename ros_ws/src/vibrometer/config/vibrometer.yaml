# Scanning laser Doppler vibrometer (Ometron VPI 4000 emulation; rig brief). SI units.
# Read by vibrometer.config.load_config (sections: instrument, scan, spectrum).
instrument:
  sample_rate_hz: 256.0          # rig brief: velocity sampled at 256 samples/s
  samples_per_record: 600        # rig brief: a record is 600 samples at one point
  bandwidth_hz: 100.0            # assumption: 256 Hz / 2.56, the usual analyser ratio of sample rate to bandwidth
  ripple_db: 0.001               # assumption: anti-alias pass-band ripple (elliptic), 1.2e-4 in amplitude
  attenuation_db: 80.0           # assumption: stop-band attenuation from the 128 Hz Nyquist frequency on
  velocity_range_mps: 2.0        # assumption: decoder full scale (no VPI 4000 data sheet at hand), above the velocities expected here
  noise_std_mps: 0.0             # assumption: noise off by default (deterministic comparisons); e.g. 1e-4 m/s for a realistic floor
  dropout_probability: 0.0       # assumption: no speckle dropouts by default
  invalid_dropout_fraction: 0.5  # assumption: a record with more than half its samples dropped out is invalidated
  seed: 0                        # assumption: seed of the noise and dropouts (SeedSequence([seed, record number]))
scan:
  mode: single                   # rig brief / issue 8: "a grid on the plate or a single point near the tip"
  x_frac: 0.95                   # physics brief s.2: measurement point near the tip, x/c
  y_frac: 0.90                   # physics brief s.2: y/L
  nx: 6                          # assumption: grid columns over x/c (mode: grid; 21 points on the plate)
  ny: 6                          # assumption: grid rows over y/L
  margin_frac: 0.05              # assumption: grid kept 5% of c, L off the plate edges
  direction: [0.0, 0.0, 1.0]     # assumption: beam along the plate normal (tunnel frame z)
  move_time_s: 0.1               # assumption: mirror move and settling between points
  start_time_s: 0.0              # assumption: the first dwell starts at instrument sample 0
  cycles: null                   # assumption: scan repeats until the run stops (null = endless)
  chord_m: 0.381                 # physics brief s.1: root chord c = 15 in
  span_m: 0.381                  # physics brief s.1: span L = c
spectrum:
  # sample rate and bandwidth: the instrument's (instrument.sample_rate_hz, .bandwidth_hz), given once
  fft_lines: 300                 # assumption: 2 x 300 = 600 samples per FFT = one record (0.427 Hz lines)
  window: hanning                # assumption: the software's default for response spectra
  averaging: magnitude           # assumption: power averaging over segments (rig brief: PSD averaged over sweep periods)
  n_averages: 10                 # rig brief: 10 sweep periods averaged
  overlap: 0.0                   # assumption: segments = records, no overlap
  n_peaks: 3                     # assumption: three dominant frequencies reported
