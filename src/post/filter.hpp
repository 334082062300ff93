// Digital low-pass filtering of sampled signals (contact force, 0–20 Hz band of EN 50367/50318).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace railcosim::post {

// Cascade of second-order sections. Each row is b0 b1 b2 a0 a1 a2 with a0 = 1; a first-order
// section has b2 = a2 = 0.
struct SosFilter {
    std::vector<std::array<double, 6>> sections;
};

// Butterworth low-pass of the given order, designed by the bilinear transform with pre-warping
// (so |H| = 1/sqrt(2), i.e. -3 dB, exactly at cutoff_hz for ONE pass).
// Sections: the first-order section (odd order) first, then the conjugate pole pairs ordered by
// increasing pole radius, so the highest-Q section comes last (same order as scipy's zpk2sos).
// Each section is scaled to unit DC gain (the overall gain is the same as scipy's, whose
// butter() puts all the gain in the first section).
// Throws std::invalid_argument on order < 1, sample_rate_hz <= 0, cutoff outside (0, Nyquist)
// or non-finite arguments.
SosFilter butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz);

// One causal pass, direct form II transposed, zero initial state.
// Call it qualified (post::apply): with a std::vector argument, ADL also finds std::apply.
std::vector<double> apply(const SosFilter& f, const std::vector<double>& x);

// Steady-state state of each section for a unit step input (scipy.signal.sosfilt_zi): two
// values per section, already scaled by the DC gain of the sections before it.
std::vector<std::array<double, 2>> steady_state_initial_conditions(const SosFilter& f);

// Zero-phase Butterworth low-pass like scipy.signal.sosfiltfilt(butter(order, cutoff, fs=...)):
// odd-extension padding at both ends, steady-state initial conditions scaled by the first
// padded sample, forward pass, backward pass, padding stripped.
// Padding length: 3*(2*nsections + 1 - n1), n1 = number of first-order sections (0 or 1), which
// is scipy's rule (3*(2*nsections+1) for even order); clamped to x.size()-1.
// NOTE the magnitude response is |H|^2: the effective order is 2*order and the gain at
// cutoff_hz is 1/2 (-6 dB), not 1/sqrt(2). The phase is zero (no time shift).
// Throws std::invalid_argument on cutoff >= Nyquist, order < 1, non-finite input.
std::vector<double> lowpass_zero_phase(const std::vector<double>& x, double sample_rate_hz,
                                       double cutoff_hz, int order);

// One-line description for result files, e.g. "zero-phase Butterworth low-pass, order 4
// (forward-backward, effective order 8), 20 Hz (-6 dB at cut-off)".
std::string describe_zero_phase_lowpass(int order, double cutoff_hz);

}  // namespace railcosim::post
