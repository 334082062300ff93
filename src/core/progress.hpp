// Progress reporting for long runs: a bar with simulated distance, rate and time remaining on a
// terminal; plain periodic log lines (every 10 %) when stderr is not a terminal (CI, batch).
#pragma once

#include <chrono>
#include <string>

namespace railcosim {

class Progress {
public:
    enum class Mode { Auto, Quiet };
    explicit Progress(std::string label, Mode mode = Mode::Auto);
    void update(double done_m, double total_m);
    void finish();

private:
    std::string label_;
    bool quiet_, tty_;
    int last_decile_ = -1;
    double last_draw_s_ = -1.0;
    std::chrono::steady_clock::time_point t0_;
    bool drawn_ = false;
};

}  // namespace railcosim
