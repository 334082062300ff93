#include "post/filter.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

namespace railcosim::post {

namespace {

void check_finite(const std::vector<double>& x) {
    for (std::size_t i = 0; i < x.size(); ++i)
        if (!std::isfinite(x[i]))
            throw std::invalid_argument(
                fmt::format("lowpass filter: input sample {} is not finite ({})", i, x[i]));
}

void check_filter(const SosFilter& f) {
    if (f.sections.empty()) throw std::invalid_argument("SOS filter has no sections");
    for (const auto& s : f.sections)
        if (s[3] != 1.0) throw std::invalid_argument("SOS filter section with a0 != 1");
}

// Direct form II transposed through the whole cascade; state z is updated in place so the
// same routine serves the zero-state and the steady-state passes.
std::vector<double> run(const SosFilter& f, std::vector<std::array<double, 2>> z,
                        const std::vector<double>& x) {
    std::vector<double> y(x);
    for (std::size_t k = 0; k < f.sections.size(); ++k) {
        const auto& s = f.sections[k];
        double z1 = z[k][0], z2 = z[k][1];
        for (double& v : y) {
            const double in = v;
            const double out = s[0] * in + z1;
            z1 = s[1] * in - s[4] * out + z2;
            z2 = s[2] * in - s[5] * out;
            v = out;
        }
    }
    return y;
}

}  // namespace

SosFilter butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz) {
    if (order < 1) throw std::invalid_argument(fmt::format("Butterworth order must be >= 1, got {}", order));
    if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0)
        throw std::invalid_argument(fmt::format("sample rate must be > 0 Hz, got {}", sample_rate_hz));
    const double nyquist_hz = 0.5 * sample_rate_hz;
    if (!std::isfinite(cutoff_hz) || cutoff_hz <= 0.0 || cutoff_hz >= nyquist_hz)
        throw std::invalid_argument(fmt::format(
            "low-pass cut-off must lie in (0, {} Hz) (Nyquist of {} Hz sampling), got {} Hz", nyquist_hz,
            sample_rate_hz, cutoff_hz));

    const double pi = std::numbers::pi;
    const double two_fs = 2.0 * sample_rate_hz;
    // Pre-warp so that the digital -3 dB point falls exactly on cutoff_hz.
    const double wa = two_fs * std::tan(pi * cutoff_hz / sample_rate_hz);

    SosFilter f;
    // Odd order: the real analog pole -wa.
    if (order % 2 == 1) {
        const double zr = (two_fs - wa) / (two_fs + wa);
        const double g = 0.5 * (1.0 - zr);  // unit DC gain: H(1) = 2g/(1 - zr)
        f.sections.push_back({g, g, 0.0, 1.0, -zr, 0.0});
    }
    // Upper-half-plane poles p_k = wa*exp(j*pi*(2k+n+1)/(2n)), k < n/2; with increasing k they
    // move away from the imaginary axis, i.e. away from the unit circle after the bilinear map,
    // so iterate k downward to put the highest-Q section last.
    const int pairs = order / 2;
    for (int k = pairs - 1; k >= 0; --k) {
        const std::complex<double> p =
            wa * std::polar(1.0, pi * (2.0 * k + order + 1.0) / (2.0 * order));
        const std::complex<double> zp = (two_fs + p) / (two_fs - p);
        const double a1 = -2.0 * zp.real();
        const double a2 = std::norm(zp);
        const double g = 0.25 * (1.0 + a1 + a2);  // zeros at z = -1: H(1) = 4g/(1 + a1 + a2)
        f.sections.push_back({g, 2.0 * g, g, 1.0, a1, a2});
    }
    return f;
}

std::vector<double> apply(const SosFilter& f, const std::vector<double>& x) {
    check_filter(f);
    return run(f, std::vector<std::array<double, 2>>(f.sections.size(), {0.0, 0.0}), x);
}

std::vector<std::array<double, 2>> steady_state_initial_conditions(const SosFilter& f) {
    check_filter(f);
    std::vector<std::array<double, 2>> zi;
    double scale = 1.0;  // DC gain of the sections before this one = its step input level
    for (const auto& s : f.sections) {
        const double den = 1.0 + s[4] + s[5];
        if (den == 0.0) throw std::invalid_argument("SOS section with a pole at z = 1 has no steady state");
        const double gain = (s[0] + s[1] + s[2]) / den;
        // DF2T at rest under a constant input u: y = gain*u, z2 = (b2 - a2*gain)u, z1 = (b1 - a1*gain)u + z2.
        const double z2 = s[2] - s[5] * gain;
        const double z1 = s[1] - s[4] * gain + z2;
        zi.push_back({scale * z1, scale * z2});
        scale *= gain;
    }
    return zi;
}

std::vector<double> lowpass_zero_phase(const std::vector<double>& x, double sample_rate_hz,
                                       double cutoff_hz, int order) {
    const SosFilter f = butterworth_lowpass(order, cutoff_hz, sample_rate_hz);
    check_finite(x);
    if (x.empty()) return {};

    const std::size_t nsec = f.sections.size();
    const std::size_t first_order = static_cast<std::size_t>(order % 2);
    const std::size_t pad = std::min<std::size_t>(3 * (2 * nsec + 1 - first_order), x.size() - 1);
    const std::size_t n = x.size();

    // Odd extension: point-reflect about the end samples so value and slope are continuous.
    std::vector<double> ext;
    ext.reserve(n + 2 * pad);
    for (std::size_t i = pad; i >= 1; --i) ext.push_back(2.0 * x[0] - x[i]);
    ext.insert(ext.end(), x.begin(), x.end());
    for (std::size_t i = 1; i <= pad; ++i) ext.push_back(2.0 * x[n - 1] - x[n - 1 - i]);

    const auto zi = steady_state_initial_conditions(f);
    auto scaled = [&zi](double v) {
        auto z = zi;
        for (auto& s : z) { s[0] *= v; s[1] *= v; }
        return z;
    };

    std::vector<double> y = run(f, scaled(ext.front()), ext);
    std::reverse(y.begin(), y.end());
    y = run(f, scaled(y.front()), y);
    std::reverse(y.begin(), y.end());
    return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(pad),
                               y.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

std::string describe_zero_phase_lowpass(int order, double cutoff_hz) {
    return fmt::format(
        "zero-phase Butterworth low-pass, order {} (forward-backward, effective order {}), {} Hz "
        "(-6 dB at cut-off)",
        order, 2 * order, cutoff_hz);
}

}  // namespace railcosim::post
