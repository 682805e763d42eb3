# The digital twin's verdict on one measured record: measured versus predicted (the follower
# plant's model vibrometer record at the same scan point and the same samples).

std_msgs/Header header
# header.stamp: time of the record's first sample (the measured record's stamp); frame "tunnel".

# Counter of this stream (+1 per residual) and the sequence numbers of the two records compared.
uint64 sequence
uint64 measured_sequence
uint64 model_sequence
# Scan point (as in VibrometerRecord) and the record's sample rate [Hz] and first sample index [1].
uint32 scan_point_index
string scan_point_id
geometry_msgs/Point position
float64 sample_rate_hz
uint64 first_sample_index
# Samples compared (both finite), and the rms of the measured and the predicted velocity [m/s].
uint32 n_samples
float64 measured_rms_mps
float64 model_rms_mps
# measured_rms / model_rms [1] (NaN if the model is at rest), and the rms of measured - model [m/s].
float64 rms_ratio
float64 residual_rms_mps
# Frequencies [Hz] of the spectra below (Welch, Hann), same length for every array.
float64[] frequency_hz
# One-sided PSD of the measured and the predicted velocity [(m/s)^2/Hz].
float64[] measured_psd
float64[] model_psd
# H1 = S_gv / S_gg from the gust probe (reference_angle_rad) to the velocity [(m/s)/rad]:
# magnitude and phase [rad] of the measured and of the predicted record; coherence [1] of each.
float64[] h1_measured_mag
float64[] h1_measured_phase_rad
float64[] h1_model_mag
float64[] h1_model_phase_rad
float64[] coherence_measured
float64[] coherence_model
# The disagreement the warning is judged on [1] (docs/twin.md), the configured bound [1], and
# whether it was exceeded.
float64 disagreement
float64 bound
bool warning
