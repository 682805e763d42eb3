# The flutter-margin monitor's estimate from measured data alone (gust probe and response; no
# model): the two critical aeroelastic modes identified on a sliding window at one airspeed, the
# Zimmerman-Weissenburger flutter margin there, and its extrapolation against dynamic pressure.

std_msgs/Header header
# header.stamp: time of the window's last sample; frame "tunnel".

uint64 sequence
# Airspeed [m/s] and dynamic pressure q = rho U^2 / 2 [Pa] of the window; its length [s] and the
# number of records in it.
float64 airspeed_mps
float64 dynamic_pressure_pa
float64 window_s
uint32 n_records
# The two identified modes (lower frequency first): frequency [Hz], damping ratio [1] and their
# standard uncertainties (same units).
float64[] frequency_hz
float64[] damping_ratio
float64[] frequency_std_hz
float64[] damping_ratio_std
# Zimmerman-Weissenburger margin F at this airspeed [rad^4/s^4], and F divided by its value at the
# first airspeed of the run (margin_normalised, non-dimensional, 1 at the start, 0 at flutter).
float64 margin
float64 margin_std
float64 margin_normalised
# Extrapolated flutter speed [m/s] with its 1-sigma interval [m/s] (NaN until two airspeeds are in),
# and the airspeeds [m/s] and margins [rad^4/s^4] the extrapolation used.
float64 predicted_flutter_speed_mps
float64 predicted_flutter_speed_low_mps
float64 predicted_flutter_speed_high_mps
float64[] speeds_used_mps
float64[] margins_used
# True when the identification is usable; reason says why not (or how it was judged).
bool valid
string reason
