# Channel map of the emulated rig's DAQ (docs/tunnel.md): what ./rig daq-sim sends and the ingest
# reads in scenarios/tunnel_ingest_udp.yaml. SI inside; each calibration is in the channel's own unit.
# "rig brief" = ../shared/brief/rig.md; the calibrations are assumptions of a plausible set-up
# (no data sheets at hand), chosen so the signals of the 20 and 44 m/s runs stay within +-10 V.
name: emulated-rig
description: the emulated rig's DAQ (gust probe, LDV decoder, pitot, tachometer), played by daq_sim
emulated: true                 # the data of this map are the model's, not a measurement
daq:
  sample_rate_hz: 2560.0       # assumption: 10 x the vibrometer's 256 Hz, a common DAQ setting (rig brief: up to tens of kHz)
  n_channels: 4                # the four channels below
  source: udp                  # rig brief: a DAQ program streams blocks as UDP
  bind: 127.0.0.1              # localhost unless told otherwise
  port: 56000                  # assumption: a free user port
  block_samples: 128           # assumption: 50 ms blocks, 2 kB datagrams
  reorder_window_s: 0.1        # assumption: a late datagram is waited for 0.1 s
records:
  sample_rate_hz: 256.0        # rig brief: velocity sampled at 256 samples/s
  samples_per_record: 600      # rig brief: a record is 600 samples at one point
  chunk_s: 0.05                # our choice: GustChunk / ChannelChunk length; 0.05 s keeps the twin's tunnel sample ->
                               # predicted record latency p99 at 76 ms with the follower at 44x real time (bench_twin.py;
                               # 0.1 s: p99 110 ms, 78x; 0.02 s: 79 ms, 25x)
channels:
  gust_probe:
    role: gust_angle
    index: 0
    unit: deg                  # rig brief: the probe's calibration is in deg per volt
    scale: 1.0                 # assumption: 1 deg per V (0.75 deg gusts: +-0.75 V)
    offset: 0.0
  ldv:
    role: ldv_velocity
    index: 1
    unit: mm/s                 # rig brief: the decoder's range setting is in mm/s per volt
    scale: 125.0               # assumption: 125 mm/s per V (a VPI-type decoder range), 1.25 m/s full scale
    offset: 0.0
    full_scale_v: 10.0
    point: {id: P001, x_m: 0.36195, y_m: 0.3429}   # physics brief s.2: x/c = 0.95, y/L = 0.90 (the vibrometer's point)
  pitot:
    role: airspeed
    index: 2
    unit: Pa                   # rig brief: pitot-static pressure transducer, U = sqrt(2 dp / rho)
    scale: 200.0               # assumption: 200 Pa per V (44 m/s: 1186 Pa, 5.9 V)
    offset: 0.0
  tach:
    role: cylinder_rate
    index: 3
    unit: Hz                   # rig brief: the cylinder's rotation (tachometer)
    scale: 5.0                 # assumption: 5 Hz per V (the sweep's 20 Hz: 4 V)
    offset: 0.0
