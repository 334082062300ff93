#include "core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace railcosim {
namespace {
std::atomic<int> g_stop{0};  // lock-free: safe to write from a signal handler
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_stop_signal(int sig) { g_stop.store(sig, std::memory_order_relaxed); }
}  // namespace

void install_stop_signal_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

ImmediateStopSignals::ImmediateStopSignals() {
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(SIGINT, &dfl, &saved_int_);
    sigaction(SIGTERM, &dfl, &saved_term_);
    // A signal that came before is still honoured: stop now, as its handler would have asked.
    if (const int sig = stop_signal()) std::raise(sig);
}

ImmediateStopSignals::~ImmediateStopSignals() {
    sigaction(SIGINT, &saved_int_, nullptr);
    sigaction(SIGTERM, &saved_term_, nullptr);
}

int stop_signal() { return g_stop.load(std::memory_order_relaxed); }

}  // namespace railcosim
