# The digital twin beside the (emulated) tunnel (docs/twin.md): the DAQ stream emulator plays a rig
# bag as the rig's DAQ would send it (volts over UDP on localhost), the ingest turns it into the rig's
# topics (/gust at the DAQ rate with the measured airspeed, the measured /vibrometer/records), the
# follower plant runs on the measured gust (/model/wing_state), the model vibrometer predicts every
# measured record at its point and samples (/model/vibrometer/records), twin_residuals compares them
# (/twin/residuals). The run ends when the stream has ended and the follower plant and the model
# vibrometer have flushed what they had. Give the bag:
#   ./rig launch ros_ws/src/deltawing_bringup/scenarios/twin_udp.yaml \
#       --set daq_sim.bag=out/demo/bag --set daq_sim.rate=4 --record out/twin/bag
# For a real tunnel: drop daq_sim and point the ingest's map at your channel map.
name: twin-udp
description: daq_sim (a rig bag over UDP) -> ingest -> follower plant + model vibrometer -> twin residuals
pacing: live                   # the DAQ streams at its own pace (daq_sim.rate plays faster)
stop_when: end_of_stream
nodes:
  daq_sim:
    parameters:
      map: channel_map_emulated.yaml   # deltawing_bringup/config: the emulated rig's channels
      bag: ''                  # --set daq_sim.bag=BAG
      rate: 1.0                # real time; --set daq_sim.rate=4 plays 4 x faster
      gate_node: delta_wing_sim  # our choice: send once the follower plant is up (its model takes 1-2 s to load)
  ingest:
    parameters:
      map: channel_map_emulated.yaml
      wait_timeout_s: 30.0     # our choice: no datagram for 30 s at all is a fault, not a wait for ever
      idle_end_s: 1.0          # our choice: 1 s without data after data: the stream ended
  delta_wing_sim:
    parameters:
      follow: true             # the follower: driven by the measured /gust, no back-pressure
      namespace: /model        # topics.MODEL_NAMESPACE: /model/wing_state, /model/mode_shapes, /model/plant/progress
      form: rom                # plant.yaml's default model (the one that made the demo bag)
      nonlinear: true
      airspeed_mps: 20.0       # start value; the follower switches to the measured airspeed
      max_lag_s: 1.0           # our choice: more than 1 s of stream behind: drop the backlog, resync
  vibrometer:
    parameters:
      follow_records: true     # the model vibrometer: predicted records at the measured points and samples
      namespace: /model
  twin_residuals:
    parameters: {}
