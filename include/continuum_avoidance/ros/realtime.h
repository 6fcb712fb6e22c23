#pragma once
/// \file realtime.h
/// \brief Real-time scheduling for the nodes of the control loop (the driver, the controller, the simulated device).

#include <string>

namespace continuum_avoidance {

/// \brief Puts every thread of the process (those that exist now) under SCHED_FIFO with `priority` (1..99); 0 does
/// nothing. Returns false and says why (e.g. no CAP_SYS_NICE / rtprio limit) if the OS refuses: the caller warns and
/// goes on (a performance setting, not a safety one).
bool setRealtimePriority(int priority, std::string& why);

}  // namespace continuum_avoidance
