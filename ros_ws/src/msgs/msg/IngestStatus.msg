# What the tunnel ingest received and lost (published once a second, latched; recorded with the run).

std_msgs/Header header
# Source kind ("udp", "topics", "csv") and what it reads (address, topics, file).
string source
string address
# Datagrams (UDP) or messages (topics) or rows (CSV) received so far.
uint64 received
# Datagrams/messages lost (sequence numbers never seen), duplicated (seen twice, dropped),
# reordered (arrived after a later one, placed at their own index).
uint64 lost
uint64 duplicated
uint64 reordered
# Samples (per channel) published so far and lost (NaN at their own index).
uint64 samples
uint64 samples_lost
# Declared DAQ rate [Hz] and the rate the stream says it runs at (frame header / time column).
float64 declared_rate_hz
float64 stream_rate_hz
# DAQ clock against the receiving PC's: seconds of data minus seconds of wall time since the
# first sample (the offset drifts when the two clocks run at different rates).
float64 clock_offset_s
float64 clock_drift_ppm
# Human-readable problems so far (a rate that differs from the declared one, a clock jump, ...);
# never empty (a single "" when there are none: see README, Interfaces).
string[] problems
