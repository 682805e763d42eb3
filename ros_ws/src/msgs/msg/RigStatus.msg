# State of one rig node (plant, gust generator, vibrometer, recorder, bridge).

uint8 STATE_IDLE=0
uint8 STATE_RUNNING=1
uint8 STATE_SWEEPING=2
uint8 STATE_DIVERGED=3
uint8 STATE_FAULT=4
# A source waits on purpose (a batch timeline hold): neither a stall nor the end of its stream.
uint8 STATE_HOLDING=5
# Working, but something is off (the twin disagrees with the tunnel beyond its bound, the follower lags).
uint8 STATE_WARNING=6

# header.stamp: time of the report (simulation time where the node has one).
std_msgs/Header header
# Name of the reporting node.
string node
# One of STATE_*.
uint8 state
# Why the node is in this state (always set for DIVERGED and FAULT), human readable.
string reason
# Simulation time the node has reached [s].
float64 sim_time_s
# Last sequence number the node published or consumed on its main stream.
uint64 last_sequence
