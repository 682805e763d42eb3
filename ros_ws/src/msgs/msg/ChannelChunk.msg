# A contiguous block of one calibrated DAQ channel (tunnel ingest): any channel that is not the gust
# probe or a laser vibrometer velocity (those become GustChunk and VibrometerRecord), e.g. the
# airspeed, the cylinder rate, a reference accelerometer.

# header.stamp: DAQ time of the first sample (first_sample_index / sample_rate_hz); frame "tunnel".
std_msgs/Header header
# Chunk counter of this channel's stream, +1 per chunk; a gap means a lost chunk.
uint64 sequence
# Channel name and role as in the channel map ("airspeed", "cylinder_rate", "reference", "other").
string channel
string role
# SI unit of values (REP-103), e.g. "m/s", "Hz", "rad", "Pa", "V".
string unit
# How values were made from the DAQ's volts: value_si = si_factor * (scale * volts + offset), the
# map's calibration in its own unit; and that unit ("mm/s per V" style text kept with the data).
float64 scale
float64 offset
float64 si_factor
string map_unit
# Index of the first sample in the DAQ stream and the DAQ sample rate [Hz].
uint64 first_sample_index
float64 sample_rate_hz
# Calibrated samples [unit]; NaN where a sample was lost (never shifted, never interpolated).
float64[] values
# Samples of this chunk that were lost (NaN in values).
uint32 n_lost
