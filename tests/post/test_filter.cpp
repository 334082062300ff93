// Tests of the Butterworth design and the zero-phase filter. Reference values come from scipy
// 1.10.1 (signal.butter / signal.sosfiltfilt) and from an independent design route below.
#include "post/filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

using namespace railcosim::post;

namespace {

constexpr double pi = std::numbers::pi;

std::vector<double> sine(double f_hz, double fs_hz, std::size_t n, double phase = 0.0) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(2.0 * pi * f_hz * static_cast<double>(i) / fs_hz + phase);
    return x;
}

// Complex amplitude of the f_hz component over samples [i0, i0+len) (len = whole periods):
// least-squares projection onto sin and cos.
std::complex<double> phasor(const std::vector<double>& x, double f_hz, double fs_hz, std::size_t i0,
                            std::size_t len) {
    std::complex<double> acc = 0.0;
    for (std::size_t i = i0; i < i0 + len; ++i)
        acc += x[i] * std::polar(1.0, -2.0 * pi * f_hz * static_cast<double>(i) / fs_hz);
    return 2.0 * acc / static_cast<double>(len);
}

// Frequency response of the cascade at f_hz.
std::complex<double> response(const SosFilter& f, double f_hz, double fs_hz) {
    const std::complex<double> q = std::polar(1.0, -2.0 * pi * f_hz / fs_hz);  // z^-1
    std::complex<double> h = 1.0;
    for (const auto& s : f.sections) h *= (s[0] + s[1] * q + s[2] * q * q) / (s[3] + s[4] * q + s[5] * q * q);
    return h;
}

using Poly = std::vector<double>;  // coefficients of q^0, q^1, ...
Poly mul(const Poly& a, const Poly& b) {
    Poly c(a.size() + b.size() - 1, 0.0);
    for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
    return c;
}
Poly power(const Poly& a, int k) {
    Poly r{1.0};
    for (int i = 0; i < k; ++i) r = mul(r, a);
    return r;
}

}  // namespace

TEST(Filter, DcGainIsOne) {
    const std::vector<double> x(500, 117.5);
    const auto y = lowpass_zero_phase(x, 1000.0, 20.0, 4);
    ASSERT_EQ(y.size(), x.size());
    // Steady-state initial conditions: a constant passes unchanged even at the ends.
    for (double v : y) EXPECT_NEAR(v, 117.5, 1e-9);
    const auto f = butterworth_lowpass(5, 20.0, 1000.0);
    EXPECT_NEAR(std::abs(response(f, 0.0, 1000.0)), 1.0, 1e-12);
    const auto step = railcosim::post::apply(f, std::vector<double>(3000, 1.0));
    EXPECT_NEAR(step.back(), 1.0, 1e-9);
    EXPECT_NEAR(step.front(), f.sections[0][0] * f.sections[1][0] * f.sections[2][0], 1e-15);  // zero initial state
}

TEST(Filter, ZeroPhaseGainAtCutoffIsOneHalf) {
    const double fs = 1000.0, fc = 20.0;
    const auto x = sine(fc, fs, 20000);
    const auto y = lowpass_zero_phase(x, fs, fc, 4);
    // Middle 10 s (200 whole periods), far from the end transients.
    const auto h = phasor(y, fc, fs, 5000, 10000) / phasor(x, fc, fs, 5000, 10000);
    EXPECT_NEAR(std::abs(h), 0.5, 1e-6);
    // One causal pass: -3 dB, |H| = 1/sqrt(2).
    const auto y1 = railcosim::post::apply(butterworth_lowpass(4, fc, fs), x);
    const auto h1 = phasor(y1, fc, fs, 5000, 10000) / phasor(x, fc, fs, 5000, 10000);
    EXPECT_NEAR(std::abs(h1), 1.0 / std::sqrt(2.0), 1e-6);
    EXPECT_NEAR(std::abs(response(butterworth_lowpass(3, fc, fs), fc, fs)), 1.0 / std::sqrt(2.0), 1e-12);
}

TEST(Filter, StopBandIsAttenuated) {
    const auto x = sine(100.0, 1000.0, 5000);
    const auto y = lowpass_zero_phase(x, 1000.0, 20.0, 4);
    EXPECT_LT(std::abs(phasor(y, 100.0, 1000.0, 1000, 3000)), 1e-5);
}

TEST(Filter, ZeroPhaseHasNoLag) {
    const double fs = 1000.0, f = 5.0;
    const auto x = sine(f, fs, 4000, 0.3);
    const auto y = lowpass_zero_phase(x, fs, 20.0, 4);
    const auto yc = railcosim::post::apply(butterworth_lowpass(4, 20.0, fs), x);

    // Lag (samples) from the phase of the 5 Hz component, middle 2 s.
    auto lag_samples = [&](const std::vector<double>& out) {
        const double dphi = std::arg(phasor(x, f, fs, 1000, 2000) / phasor(out, f, fs, 1000, 2000));
        return dphi / (2.0 * pi * f) * fs;
    };
    EXPECT_LT(std::abs(lag_samples(y)), 1.0);
    EXPECT_LT(std::abs(lag_samples(y)), 1e-6);
    EXPECT_GT(lag_samples(yc), 10.0);  // the causal pass does lag (~21 samples): the measure works

    // Peak positions: every input maximum in the middle has its output maximum within 1 sample.
    int peaks = 0;
    for (std::size_t i = 1000; i + 1 < 3000; ++i) {
        if (x[i] > x[i - 1] && x[i] >= x[i + 1]) {
            std::size_t best = i;
            for (std::size_t j = i - 50; j <= i + 50; ++j)
                if (y[j] > y[best]) best = j;
            EXPECT_EQ(best, i) << "peak at sample " << i;  // integer lag 0 = less than 1 sample
            ++peaks;
        }
    }
    EXPECT_EQ(peaks, 10);
}

TEST(Filter, SosMatchesScipyButter) {
    // scipy.signal.butter(N, 20, fs=1000, output='sos'); scipy puts the whole gain k in the first
    // section, railcosim gives each section unit DC gain: compare denominators, the product of
    // the b0 (= k) and the numerator shapes.
    struct Ref { int order; std::vector<std::array<double, 2>> den; double k; };
    const std::vector<Ref> refs = {
        {4, {{-1.7783134881394349, 0.79244747183294684}, {-1.8934156010225003, 0.90846441294929525}}, 1.32937288987529e-05},
        {3, {{-0.88161859236318896, 0.0}, {-1.8672172168514867, 0.88205780478563955}}, 0.00021960621122536214},
        {5, {{-0.88161859236318896, 0.0}, {-1.8015573988553768, 0.81587612447275293},
             {-1.9102454085891221, 0.92542798333518261}}, 8.04235642197117e-07},
    };
    for (const auto& r : refs) {
        const auto f = butterworth_lowpass(r.order, 20.0, 1000.0);
        ASSERT_EQ(f.sections.size(), r.den.size()) << "order " << r.order;
        double k = 1.0;
        for (std::size_t i = 0; i < r.den.size(); ++i) {
            const auto& s = f.sections[i];
            EXPECT_EQ(s[3], 1.0);
            EXPECT_NEAR(s[4], r.den[i][0], 1e-13) << "order " << r.order << " section " << i;
            EXPECT_NEAR(s[5], r.den[i][1], 1e-13) << "order " << r.order << " section " << i;
            const bool first_order = r.den[i][1] == 0.0;
            EXPECT_NEAR(s[1] / s[0], first_order ? 1.0 : 2.0, 1e-14);
            EXPECT_NEAR(s[2] / s[0], first_order ? 0.0 : 1.0, 1e-14);
            k *= s[0];
        }
        EXPECT_NEAR(k / r.k, 1.0, 1e-12) << "order " << r.order;
    }
}

TEST(Filter, SosMatchesDirectBilinearOfFullTransferFunction) {
    // Independent route: Butterworth polynomial B(s) = sum c_k s^k from the product recurrence
    // c_{k+1} = c_k cos(k pi/2n) / sin((k+1) pi/2n) (no poles), then s = (2 fs)(1-q)/(1+q),
    // q = z^-1, with pre-warped wa: H = (1+q)^n / sum c_k r^k (1-q)^k (1+q)^(n-k), r = 2 fs / wa.
    for (int n : {4, 3, 6}) {
        const double fs = 1000.0, fc = 20.0;
        const double r = 1.0 / std::tan(pi * fc / fs);
        std::vector<double> c(n + 1);
        c[0] = 1.0;
        for (int k = 0; k < n; ++k) c[k + 1] = c[k] * std::cos(k * pi / (2 * n)) / std::sin((k + 1) * pi / (2 * n));
        EXPECT_NEAR(c[n], 1.0, 1e-12);
        Poly den(n + 1, 0.0);
        for (int k = 0; k <= n; ++k) {
            const Poly term = mul(power({1.0, -1.0}, k), power({1.0, 1.0}, n - k));
            for (int i = 0; i <= n; ++i) den[i] += c[k] * std::pow(r, k) * term[i];
        }
        Poly num = power({1.0, 1.0}, n);
        const double a0 = den[0];
        for (auto& v : den) v /= a0;
        for (auto& v : num) v /= a0;

        const auto f = butterworth_lowpass(n, fc, fs);
        Poly b{1.0}, a{1.0};
        for (const auto& s : f.sections) {
            b = mul(b, {s[0], s[1], s[2]});
            a = mul(a, {s[3], s[4], s[5]});
        }
        for (int i = 0; i <= n; ++i) {
            EXPECT_NEAR(a[i], den[i], 1e-11 * std::max(1.0, std::abs(den[i]))) << "order " << n << " a" << i;
            EXPECT_NEAR(b[i] / num[i], 1.0, 1e-10) << "order " << n << " b" << i;
        }
    }
}

TEST(Filter, ZeroPhaseMatchesScipySosfiltfilt) {
    // x as below; y = scipy.signal.sosfiltfilt(butter(N, 20, fs=1000, output='sos'), x).
    std::vector<double> x(40);
    for (int i = 0; i < 40; ++i) x[i] = std::sin(0.1 * i) + 0.5 * std::cos(0.37 * i) + 0.01 * i + (i % 7 == 0 ? 0.8 : 0.0);
    const std::vector<std::size_t> idx = {0, 1, 5, 13, 20, 27, 38, 39};
    const std::vector<double> y4 = {1.3910899652402677, 1.3751150434642685, 1.2947898737528418, 1.0761698229907137,
                                    0.8429665278729063, 0.601660808543894,  0.335985920070376,  0.32324704980651253};
    const std::vector<double> y3 = {1.4210728895134472, 1.3895770729709003, 1.267916280646535, 1.057391104742194,
                                    0.8548504343688381, 0.5906700488742307, 0.2053320509137167, 0.1829759540075343};
    const auto r4 = lowpass_zero_phase(x, 1000.0, 20.0, 4);
    const auto r3 = lowpass_zero_phase(x, 1000.0, 20.0, 3);  // odd order: scipy pads 12, not 15
    for (std::size_t j = 0; j < idx.size(); ++j) {
        EXPECT_NEAR(r4[idx[j]], y4[j], 1e-10) << "order 4, sample " << idx[j];
        EXPECT_NEAR(r3[idx[j]], y3[j], 1e-10) << "order 3, sample " << idx[j];
    }
}

TEST(Filter, ShortInputs) {
    EXPECT_TRUE(lowpass_zero_phase({}, 1000.0, 20.0, 4).empty());
    const auto one = lowpass_zero_phase({42.0}, 1000.0, 20.0, 4);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_NEAR(one[0], 42.0, 1e-9);
    const auto few = lowpass_zero_phase({1.0, 2.0, 3.0, 4.0, 5.0}, 1000.0, 20.0, 4);  // padding clamped to 4
    ASSERT_EQ(few.size(), 5u);
    for (double v : few) EXPECT_TRUE(std::isfinite(v));
}

TEST(Filter, RejectsBadArguments) {
    const std::vector<double> x(100, 1.0);
    EXPECT_THROW(lowpass_zero_phase(x, 1000.0, 500.0, 4), std::invalid_argument);  // = Nyquist
    EXPECT_THROW(lowpass_zero_phase(x, 1000.0, 600.0, 4), std::invalid_argument);
    EXPECT_THROW(lowpass_zero_phase(x, 1000.0, 0.0, 4), std::invalid_argument);
    EXPECT_THROW(lowpass_zero_phase(x, 1000.0, 20.0, 0), std::invalid_argument);
    EXPECT_THROW(lowpass_zero_phase(x, 0.0, 20.0, 4), std::invalid_argument);
    auto bad = x;
    bad[50] = std::nan("");
    EXPECT_THROW(lowpass_zero_phase(bad, 1000.0, 20.0, 4), std::invalid_argument);
    bad[50] = INFINITY;
    EXPECT_THROW(lowpass_zero_phase(bad, 1000.0, 20.0, 4), std::invalid_argument);
    EXPECT_NO_THROW(lowpass_zero_phase(x, 1000.0, 499.0, 4));
}

TEST(Filter, DescriptionNamesTypeAndOrder) {
    const auto d = describe_zero_phase_lowpass(4, 20.0);
    EXPECT_NE(d.find("Butterworth"), std::string::npos);
    EXPECT_NE(d.find("order 4"), std::string::npos);
    EXPECT_NE(d.find("20 Hz"), std::string::npos);
}
