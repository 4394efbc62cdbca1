// The scheduling policy of a realtime process (scenario key realtime.priority).
#pragma once

#include <string>

namespace cefc::runtime {

/// The scheduling policy of the calling thread, applied at construction: SCHED_FIFO at
/// `priority` (1..99) or nothing (0). Make it before the DDS participant: Cyclone's
/// threads are created with the creator's policy (PTHREAD_INHERIT_SCHED), so the
/// receive and event threads run at the same priority as the control loop. A refusal
/// (no root / CAP_SYS_NICE, a container without it) is recorded, not thrown: the
/// process then runs time-shared and says so in its log and JSON.
struct FifoScheduling {
  explicit FifoScheduling(int priority);
  int requested = 0;    ///< the priority asked for; 0 = time-shared
  bool applied = false; ///< SCHED_FIFO is in effect
  std::string error;    ///< why it was refused ("" when applied or not asked for)
};

}  // namespace cefc::runtime
