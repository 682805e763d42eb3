# Coupled aeroelastic plant and its analyses (delta_wing_sim.plant, delta_wing_sim.analyses). SI units.
# Sources: "brief" = /shared/brief/physics.md; "paper" = Tang, Henry & Dowell, J. Aircraft (~2000).
plant:
  air_density_kg_m3: 1.225     # brief s.1: incompressible air, rho_inf = 1.225 kg/m^3
  form: rom                    # brief s.4: ROM (R_a modes + static correction); 'full' = all 645 vortices
  rom_modes: 9                 # brief s.4: R_a = 9
  load_point: split            # our choice (the brief leaves it open), by evidence: docs/plant.md "Load point"
  nonlinear: true              # brief s.2: von Karman cubic force F_N on; false = linear (F_N = 0)
  inplane_option: modes        # brief s.2: m_xy = 10 in-plane modes (paper); 'exact' = full condensation
  divergence_bound_w_over_h: 50.0  # our choice: the von Karman modal model is meant for w ~ h (LCO ~ h,
                               # brief s.2); |w/h| > 50 is far outside it, so the run stops with a reason
  newton_tol: 1.0e-10          # our choice: Newton step below 1e-10 of the thickness-scaled coordinate
  max_newton: 20               # our choice: the brief expects 2-3 iterations; 20 means failure
  # calibration knobs (rig calibrate, docs/plant.md "Calibration"): not physics, fitted to a measurement
  damping_ratio: null          # null: structure.yaml damping_ratio (brief s.1 / paper: measured 0.04, every mode)
  stiffening_scale: 1.0        # our choice: multiplier of the von Karman force F_N; 1 = the model (brief s.2)
  gust_gain: 1.0               # our choice: fraction of the probe's gust angle reaching the wing; 1 = all of it
analyses:
  flutter_speeds_m_s: [5.0, 60.0, 1.0]   # our choice: V-g grid start, stop, step (brief s.6: U_F in 35-45)
  lco_speed_m_s: 44.0          # brief s.6: U = 44 m/s above flutter
  lco_disturbance_w_over_h: 0.1  # our choice: initial q along mode 1, w/h at the measurement point
  lco_duration_s: 8.0          # our choice: transient + settled window
  lco_window_s: 2.0            # our choice: last 2 s analysed
  harmonic_speed_m_s: 20.0     # brief s.6: below-flutter case
  harmonic_amplitude_deg: 0.75 # brief s.5: g0 = 0.75 deg
  harmonic_freqs_hz: [0.5, 40.0, 0.5]  # issue 5 benchmark: 0-40 Hz in 0.5 Hz steps (0 Hz is no gust)
  harmonic_settle_s: 1.0       # our choice: >= 6 time constants 1/(zeta omega_1) = 0.53 s at 7.5 Hz
  harmonic_measure_s: 0.5      # our choice: rms window after settling
  sweep_duration_s: 2.8        # brief s.5: T = 2.8 s
  sweep_f_low_hz: 0.0          # brief s.5: 0 -> 40 Hz and back
  sweep_f_high_hz: 40.0
  rms_freqs_hz: [0.0, 1.0, 10.0, 20.0]  # brief s.6: natural LCO, 1, 10, 20 Hz at g0 = 0.75 deg
  rms_speeds_m_s: [5.0, 50.0, 1.0]
  rms_duration_s: 4.0          # our choice: transient + window per (U, f)
  rms_window_s: 1.5            # our choice
  # ./rig paper (analyses/paper.py): the figure cases beyond the sections above
  paper_fft_freqs_hz: [5.0, 12.0]      # brief s.6: FFTs of steady responses (f and 3f); 12 Hz near the nonlinear peak
  paper_fft_duration_s: 4.0            # our choice: run per FFT case; the FFT takes the second half (settled)
  paper_fft_max_hz: 100.0              # our choice: frequency axis of the FFT panels (3f of a 30 Hz gust is 90 Hz)
  paper_lco_gust_freqs_hz: [0.1, 12.0, 30.0]       # brief s.6: gust cases at the LCO speed (0.1, 12, 30 Hz)
  paper_lco_gust_amplitudes_deg: [0.75, 0.75, 0.1] # brief s.6: g0 = 0.75 deg; 30 Hz at 0.1 deg (LCO quenching)
  paper_lco_gust_durations_s: [12.0, 4.0, 4.0]     # our choice: run per case (0.1 Hz: more than one gust period)
  paper_lco_gust_window_s: 1.0         # our choice: rms over the last 1 s of each gust case
  # 44 m/s cases from the developed natural LCO (lco_speed_m_s, lco_disturbance_w_over_h; docs/plant.md)
  paper_44_lco_settle_s: 4.0           # our choice: unforced run from the disturbance before t = 0 (settled within 1 s from 0.1)
  paper_44_gust_on_s: 1.2              # paper (issue 18): the gust is switched on at t = 1.2 s, on the developed LCO
  paper_44_sweep_amplitudes_deg: [0.75, 0.1]  # brief s.6, issue 18: sweeps up and down at 0.75 and 0.1 deg (sweep_* keys: T, band)
  paper_44_sweep_tail_s: 1.0           # our choice: run on after the sweep ends (the LCO comes back)
  paper_44_harmonic_amplitudes_deg: [0.75, 0.1]  # issue 18 (brief s.5 amplitudes): 44 m/s frequency response (harmonic_* keys: grid, settle, window)
  paper_44_jump_fraction: 0.05         # our choice: |up - down| above 5 % of the branch peak = two steady states (as analyses/branches.py)
  paper_44_lock_fraction: 0.1          # our choice: LCO part (not at the gust's odd harmonics) below 10 % of the natural LCO rms = quenched
  paper_44_fft_freqs_hz: [1.0, 10.0, 20.0, 25.0, 30.0]  # issue 18: the paper's FFTs of harmonic responses at 44 m/s
  paper_44_fft_amplitude_deg: 0.1      # issue 18: g0 = 0.1 deg for those FFTs (brief s.6: 30 Hz quenches the LCO)
  paper_44_fft_run_s: 6.0              # our choice: run after the gust is switched on
  paper_44_fft_window_s: 4.0           # our choice: FFT of the last 4 s (0.25 Hz resolution, 4 periods at 1 Hz)
  paper_branch_amplitudes_deg: [0.75, 1.0, 1.5, 2.0]  # brief s.6: amplitude at which up/down branches separate (docs/plant.md)
  paper_branch_freqs_hz: [8.0, 20.0, 0.1]  # our choice: start, stop, step around the first resonance (docs/plant.md: 0.1 Hz step)
  paper_branch_settle_s: 3.0           # our choice: docs/plant.md, 1 s settling overstates hysteresis near the fold
  paper_quick_harmonic_step_hz: 1.0    # our choice: --quick (smoke run) harmonic frequency step
  paper_quick_rms_speed_step_m_s: 5.0  # our choice: --quick rms-vs-speed speed step
  paper_quick_branch_step_hz: 0.25     # our choice: --quick branch-study frequency step
