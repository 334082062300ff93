// Clean stop on SIGINT / SIGTERM: the handler only records the signal; long loops poll
// stop_signal() and end the run at a step boundary, keeping what they have (marked incomplete).
#pragma once

namespace railcosim {

void install_stop_signal_handlers();
// 0 while no stop was requested, else the signal number (SIGINT or SIGTERM).
int stop_signal();

}  // namespace railcosim
