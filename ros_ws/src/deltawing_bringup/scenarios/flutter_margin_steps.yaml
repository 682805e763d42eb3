# Flutter-margin monitor (issue 17, part 3): the emulated rig with continuous turbulence, the
# airspeed stepped from 20 m/s towards flutter (39.16 m/s, `./rig flutter`) and stopped below it
# at 34 m/s; the flutter_monitor identifies the flutter pair (modes 1 and 2) from the vibrometer's
# records and the gust probe alone, and extrapolates the Zimmerman-Weissenburger margin against
# dynamic pressure to the flutter speed (docs/twin.md). Batch pacing. Run and report it with
#   ./rig launch ros_ws/src/deltawing_bringup/scenarios/flutter_margin_steps.yaml --record out/fm/bag
#   ./rig report out/fm/bag --out out/fm
name: flutter-margin-steps
description: Dryden turbulence 0.002 m/s rms, airspeed 20-24-28-31-34 m/s (44 s each), single-point vibrometer, flutter monitor
pacing: batch
stop_when: end_of_stream
nodes:
  gust_generator:
    parameters:
      # Dryden turbulence (physics brief s.5, beyond the paper: the broadband gust of a modal test).
      # intensity 0.002 m/s (0.006 deg rms angle): the margin method assumes a linear system, so the
      #   plate must stay in its near-linear range at every step. Measured on the ROM plant (20 s of
      #   this turbulence, nonlinear versus linear plant, rms of the difference of w/h over the
      #   linear rms): 0.02 m/s gives 1.6 % at 20 m/s but 26 % at 34 m/s (w/h 0.17 rms), 0.005 m/s
      #   0.1 % and 4.2 % (w/h 0.047 rms at 34 m/s); 0.002 m/s keeps w/h below 0.02 rms and the
      #   difference near 1 % up to 34 m/s. The response is noise-free (vibrometer noise off), so a
      #   small amplitude costs the identification nothing.
      # scale_length_m 0.1: flat gust-angle spectrum (Dryden break 32 Hz at the config's 20 m/s)
      #   over the identification band 3-60 Hz, as the modal scenario (tunnel_20ms_grid_modal.yaml).
      # seed 0: any fixed seed (determinism, rig brief).
      config_yaml: "{mode: dryden, airspeed_m_s: 20.0, seed: 0, intensity_m_s: 0.002, scale_length_m: 0.1, component: vertical}"
      airspeed_mps: 20.0
      chunk_size: 256
      window_samples: 4096
      # 5 steps of 44 s: settle 2 s + the monitor's 40 s window + 2 s, so the last estimate at each
      # airspeed has a whole window (measured on the linear plant: 40 s windows of 2048-sample
      # segments keep frequency within 1.6 % and damping within 7 %, twin/flutter_margin.py).
      duration_s: 220.0
  delta_wing_sim:
    parameters:
      airspeed_mps: 20.0        # must equal the generator's
      form: rom
      nonlinear: true           # the plant as in the tunnel scenarios; the small gust keeps it linear
      inplane_option: modes
  vibrometer:
    parameters:
      scan_mode: single         # vibrometer.yaml scan: one point near the tip (x/c 0.95, y/L 0.9)
  flutter_monitor:
    parameters:
      window_s: 40.0
      settle_s: 2.0
      band_hz: [3.0, 60.0]
      update_period_s: 2.0
timeline:
  - {at_s: 44.0, action: set_airspeed, airspeed_mps: 24.0}
  - {at_s: 88.0, action: set_airspeed, airspeed_mps: 28.0}
  - {at_s: 132.0, action: set_airspeed, airspeed_mps: 31.0}
  - {at_s: 176.0, action: set_airspeed, airspeed_mps: 34.0}
