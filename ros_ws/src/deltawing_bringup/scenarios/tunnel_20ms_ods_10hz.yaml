# The paper's vibration-shape measurement at U = 20 m/s (issue 16): a harmonic gust at 10.5 Hz,
# 0.75 deg, and the scanning vibrometer over its grid (21 points, 600-sample records at 256 Hz,
# each with the gust probe's angle as reference), so every point has its rms velocity and its
# response (magnitude and phase) relative to the gust at 10.5 Hz: the operating deflection shape.
# Batch pacing. Record it with
#   ./rig launch ros_ws/src/deltawing_bringup/scenarios/tunnel_20ms_ods_10hz.yaml --record out/ods/bag
name: tunnel-20ms-ods-10hz
description: tunnel vibration shape, U = 20 m/s, harmonic gust 10.5 Hz 0.75 deg, vibrometer grid, 2 passes
pacing: batch
stop_when: end_of_stream
nodes:
  gust_generator:
    parameters:
      # harmonic gust (physics brief s.5); 10.5 Hz: the frequency of the paper's vibration-shape
      # figure (issue 16); 0.75 deg: the paper's gust amplitude (physics brief s.5, rig brief)
      config_yaml: "{mode: harmonic, airspeed_m_s: 20.0, frequency_hz: 10.5, amplitude_deg: 0.75, phase_deg: 0.0}"
      airspeed_mps: 20.0        # physics brief s.6: the below-flutter case
      chunk_size: 256           # as the tunnel scenario (tunnel_20ms_rsc_sweep.yaml)
      window_samples: 4096
      # 2 scan passes of 21 x 626 samples / 256 Hz = 51.35 s each (vibrometer.yaml): the second
      # pass is in the steady state (the start transient decays in < 0.5 s at zeta >= 0.07 of the
      # aeroelastic modes, `./rig flutter`). A launch's first record (point 1 of pass 1) is not
      # whole and is skipped (vibrometer.instrument), so 105.5 s lets that point take its second
      # record at the start of a third pass (record 42 ends at 105.05 s).
      duration_s: 105.5
  delta_wing_sim:
    parameters:
      airspeed_mps: 20.0        # must equal the generator's (one gust sample per dx/U step)
      form: rom
      nonlinear: true           # the von Karman plate (m_xy = 10) as in the tunnel scenarios
      inplane_option: modes
  vibrometer:
    parameters:
      scan_mode: grid           # vibrometer.yaml scan: 6 x 6 grid, 5 % margin -> 21 points on the plate
