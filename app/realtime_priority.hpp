// A real-time priority for the calling thread, where the system grants one (root or
// CAP_SYS_NICE): a loop paced by the clock must win the CPU over anything else of ours and of the
// machine's. Otherwise the thread stays as it is, and its pace statistics say how it went.
#pragma once

#include <algorithm>

#include <pthread.h>
#include <sched.h>

namespace dorsa::app {

/// SCHED_FIFO at priority 50 (or the system's highest, if lower); true when granted.
inline bool request_realtime_priority() {
  sched_param priority{};
  priority.sched_priority = std::min(50, sched_get_priority_max(SCHED_FIFO));
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &priority) == 0;
}

}  // namespace dorsa::app
