#include "runtime/stop_signal.hpp"

#include <csignal>

namespace cefc::runtime {
namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int) { g_stop.store(true, std::memory_order_relaxed); }
}  // namespace

void install_stop_handlers(SecondSignal second) {
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = second == SecondSignal::kDefaultAction ? SA_RESETHAND : 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed); }

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }

const std::atomic<bool>& stop_flag() noexcept { return g_stop; }

}  // namespace cefc::runtime
