#include "core/progress.hpp"

#include "core/interrupt.hpp"

#include <cstdio>
#include <unistd.h>

#include <fmt/format.h>

namespace railcosim {

Progress::Progress(std::string label, Mode mode)
    : label_(std::move(label)), quiet_(mode == Mode::Quiet), tty_(::isatty(STDERR_FILENO) == 1),
      t0_(std::chrono::steady_clock::now()) {}

void Progress::update(double done_m, double total_m) {
    if (quiet_ || total_m <= 0.0) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double frac = std::min(1.0, done_m / total_m);
    const double rate = el > 0.0 ? done_m / el : 0.0;  // simulated metres per wall second
    const double eta = rate > 0.0 ? (total_m - done_m) / rate : 0.0;
    if (tty_) {
        if (el - last_draw_s_ < 0.1 && frac < 1.0) return;
        last_draw_s_ = el;
        const int width = 30, fill = static_cast<int>(frac * width);
        std::fprintf(stderr, "\r%s [%s%s] %5.1f%%  %7.1f / %.1f m  %6.1f m/s  ETA %5.1f s ", label_.c_str(),
                     std::string(static_cast<std::size_t>(fill), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - fill), '.').c_str(), 100.0 * frac, done_m, total_m,
                     rate, eta);
        std::fflush(stderr);
        drawn_ = true;
    } else {
        const int decile = static_cast<int>(frac * 10.0 + 1e-9);
        if (decile == last_decile_) return;
        last_decile_ = decile;
        std::fprintf(stderr, "%s: %3d%%  %.1f / %.1f m  (%.1f m/s simulated per wall second, %.1f s left)\n",
                     label_.c_str(), decile * 10, done_m, total_m, rate, eta);
    }
}

void Progress::finish() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
    if (!quiet_ && !tty_ && last_decile_ >= 0 && last_decile_ < 10 && stop_signal() == 0) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        std::fprintf(stderr, "%s: done in %.1f s\n", label_.c_str(), el);
    }
}

}  // namespace railcosim
