#include "runtime/scheduling.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>

namespace cefc::runtime {

FifoScheduling::FifoScheduling(int priority) : requested(priority) {
  if (priority <= 0) return;
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    applied = true;
  } else {
    error = "sched_setscheduler(SCHED_FIFO, " + std::to_string(priority) + "): " + std::strerror(errno);
  }
}

}  // namespace cefc::runtime
