# Real tunnel data in, emulated (docs/tunnel.md): the DAQ stream emulator plays a rig bag as the
# emulated rig's DAQ would send it (volts as std_msgs/Float64MultiArray blocks, a topic per channel), the ingest turns the datagrams
# into the rig's topics (GustChunk, VibrometerRecord, ChannelChunk), the recorder keeps them. The
# run ends when the daq_sim stream has ended and the ingest has flushed. Give the bag:
#   ./rig launch ros_ws/src/deltawing_bringup/scenarios/tunnel_ingest_topics.yaml \
#       --set daq_sim.bag=out/demo/bag --set daq_sim.rate=4 --record out/ingest/bag
# For a real tunnel: drop daq_sim and point the ingest's map at your channel map.
name: tunnel-ingest-topics
description: daq_sim (a rig bag as DAQ volts on std_msgs topics) -> ingest -> rig topics
pacing: live                   # the DAQ streams at its own pace (daq_sim.rate plays faster)
stop_when: end_of_stream
nodes:
  ingest:
    parameters:
      map: channel_map_emulated_topics.yaml   # deltawing_bringup/config: the emulated rig's channels
      wait_timeout_s: 30.0     # our choice: no datagram for 30 s at all is a fault, not a wait for ever
      idle_end_s: 1.0          # our choice: 1 s without data after data: the stream ended
  daq_sim:
    parameters:
      map: channel_map_emulated_topics.yaml
      bag: ''                  # --set daq_sim.bag=BAG
      rate: 1.0                # real time; --set daq_sim.rate=4 plays 4 x faster
