# Experimental modal analysis at U = 20 m/s (issue 16): the scanning vibrometer walks its grid (21
# points on the plate, 600-sample records at 256 Hz) while a small broadband gust excites the
# plate; every record carries the gust probe's angle as its reference channel, so `./rig modal`
# estimates H1 = velocity / gust angle per point, averaged over the scan passes, and identifies
# the modes (LSCF/LSFD). Batch pacing. Record it and analyse it with
#   ./rig launch ros_ws/src/deltawing_bringup/scenarios/tunnel_20ms_grid_modal.yaml --record out/modal/bag
#   ./rig modal out/modal/bag --plot out/modal
name: tunnel-20ms-grid-modal
description: tunnel modal test, U = 20 m/s, Dryden gust 0.006 m/s rms, vibrometer grid, 8 records per point
pacing: batch
stop_when: end_of_stream
nodes:
  gust_generator:
    parameters:
      # Dryden turbulence (physics brief s.5, beyond the paper: the broadband gust of a modal test).
      # intensity 0.006 m/s: 0.017 deg rms angle, so w/h near the tip stays below 0.02 rms (0.08
      #   peak); the plate's cubic stiffening is 0.8 of the linear stiffness at w/h = 1
      #   (docs/structure.md), so at these amplitudes it shifts the first frequency by < 0.1 %: a
      #   linear test, as a modal analysis needs (assumption of this scenario).
      # scale_length_m 0.1: the gust-angle spectrum is flat within 1.5 dB from 0 to 50 Hz (Dryden
      #   break at U / (2 pi L) = 32 Hz), covering the first three modes (7.5-34 Hz, brief s.1) with
      #   equal excitation (assumption; tunnel eddies are larger, 0.5 m in dryden.yaml).
      # seed 0: any fixed seed (determinism, rig brief).
      config_yaml: "{mode: dryden, airspeed_m_s: 20.0, seed: 0, intensity_m_s: 0.006, scale_length_m: 0.1, component: vertical}"
      airspeed_mps: 20.0        # physics brief s.6: the below-flutter case
      chunk_size: 256           # as the tunnel scenario (tunnel_20ms_rsc_sweep.yaml)
      window_samples: 4096
      # 8 scan passes: a pass is 21 points x (600 samples + 0.1 s move = 626 samples) / 256 Hz
      # = 51.35 s (vibrometer.yaml), so 8 passes = 410.8 s give 8 records (averages of H1) per
      # point (assumption: enough for a mean coherence above 0.98 at 0.43 Hz lines). The
      # instrument starts with its first whole record (record 0, the first point of pass 1, is
      # not whole in a launch: vibrometer.instrument), so 414 s lets that point take its 8th
      # record at the start of a ninth pass (record 168 ends at 413.2 s).
      duration_s: 414.0
  delta_wing_sim:
    parameters:
      airspeed_mps: 20.0        # must equal the generator's (one gust sample per dx/U step)
      form: rom
      nonlinear: true           # the plant as in the tunnel scenarios; the small gust keeps it linear
      inplane_option: modes
  vibrometer:
    parameters:
      scan_mode: grid           # vibrometer.yaml scan: 6 x 6 grid, 5 % margin -> 21 points on the plate
