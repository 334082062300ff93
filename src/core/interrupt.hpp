// Clean stop on SIGINT / SIGTERM: the handler only records the signal; long loops poll
// stop_signal() and end the run at a step boundary, keeping what they have (marked incomplete).
#pragma once

#include <csignal>

namespace railcosim {

void install_stop_signal_handlers();

// While alive, SIGINT and SIGTERM end the process at once (their default action); the previous
// handlers come back when it goes. For work that writes nothing and does not poll stop_signal():
// loading, building and initialising a model, which on a large case takes minutes in a single
// factorisation and would otherwise ignore Ctrl-C until the time loop.
class ImmediateStopSignals {
public:
    ImmediateStopSignals();
    ~ImmediateStopSignals();
    ImmediateStopSignals(const ImmediateStopSignals&) = delete;
    ImmediateStopSignals& operator=(const ImmediateStopSignals&) = delete;

private:
    struct sigaction saved_int_ {}, saved_term_ {};
};
// 0 while no stop was requested, else the signal number (SIGINT or SIGTERM).
int stop_signal();

}  // namespace railcosim
