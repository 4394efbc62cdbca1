#include "agent/in_memory_transport.hpp"

#include <stdexcept>
#include <string>

namespace cefc::agent {

InMemoryBus::InMemoryBus(int n) : n_(n) {
  if (n < 1) throw std::invalid_argument("InMemoryBus: n = " + std::to_string(n) + " (must be >= 1)");
  in_.resize(static_cast<std::size_t>(n) + 1);
}

InMemoryBus::~InMemoryBus() = default;

std::unique_ptr<InMemoryTransport> InMemoryBus::connect(int robot) {
  if (robot < 1 || robot > n_) {
    throw std::invalid_argument("InMemoryBus::connect: robot = " + std::to_string(robot) +
                                " (must be in [1, " + std::to_string(n_) + "])");
  }
  std::lock_guard lock(mu_);
  Inbox& box = in_[static_cast<std::size_t>(robot)];
  box = Inbox{};
  box.incarnation = next_incarnation_++;
  return std::unique_ptr<InMemoryTransport>(new InMemoryTransport(*this, robot, box.incarnation));
}

void InMemoryBus::publish_pose(const PoseSample& p) {
  if (p.robot_id < 1 || p.robot_id > n_) return;
  {
    std::lock_guard lock(mu_);
    in_[static_cast<std::size_t>(p.robot_id)].poses.push_back(p);
  }
  cv_.notify_all();
}

void InMemoryBus::deliver_state_locked(const StateSample& s) {
  for (const int to : {s.robot_id - 1, s.robot_id + 1}) {
    if (to >= 1 && to <= n_) in_[static_cast<std::size_t>(to)].states.push_back(s);
  }
}

void InMemoryBus::publish_state(const StateSample& s) {
  {
    std::lock_guard lock(mu_);
    deliver_state_locked(s);
  }
  cv_.notify_all();
}

void InMemoryBus::publish_stop(std::uint64_t writer) {
  {
    std::lock_guard lock(mu_);
    for (Inbox& b : in_) b.stops.push_back(writer);
  }
  cv_.notify_all();
}

void InMemoryBus::lose_writer(int robot, std::uint64_t writer) {
  {
    std::lock_guard lock(mu_);
    for (const int to : {robot - 1, robot + 1}) {
      if (to >= 1 && to <= n_) {
        in_[static_cast<std::size_t>(to)].lost.emplace_back(robot, writer);
      }
    }
  }
  cv_.notify_all();
}

void InMemoryBus::take_commands(std::vector<CommandSample>& out) {
  std::lock_guard lock(mu_);
  out.insert(out.end(), commands_.begin(), commands_.end());
  commands_.clear();
}

void InMemoryBus::wait_commands(std::chrono::nanoseconds timeout) {
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return !commands_.empty(); });
}

bool InMemoryTransport::current_locked() const {
  return bus_->in_[static_cast<std::size_t>(robot_)].incarnation == incarnation_;
}

bool InMemoryTransport::ready_locked(unsigned channels) const {
  if (!current_locked()) return false;
  const auto& b = bus_->in_[static_cast<std::size_t>(robot_)];
  return ((channels & kPoses) && !b.poses.empty()) ||
         ((channels & kStates) && (!b.states.empty() || !b.lost.empty())) ||
         ((channels & kControl) && !b.stops.empty());
}

void InMemoryTransport::poll(Inbox& in, unsigned channels) {
  poses_.clear();
  states_.clear();
  lost_.clear();
  stops_.clear();
  {
    std::lock_guard lock(bus_->mu_);
    if (!current_locked()) return;
    auto& b = bus_->in_[static_cast<std::size_t>(robot_)];
    if (channels & kPoses) {
      poses_.assign(b.poses.begin(), b.poses.end());
      b.poses.clear();
    }
    if (channels & kStates) {
      states_.assign(b.states.begin(), b.states.end());
      b.states.clear();
      lost_.assign(b.lost.begin(), b.lost.end());
      b.lost.clear();
    }
    if (channels & kControl) {
      stops_.assign(b.stops.begin(), b.stops.end());
      b.stops.clear();
    }
  }
  for (const auto& s : states_) in.on_state(s);
  for (const auto& [robot, writer] : lost_) in.on_writer_lost(robot, "writer lost (in memory)", writer);
  for (const auto& p : poses_) in.on_pose(p);
  for (const std::uint64_t w : stops_) in.on_stop(w);
}

void InMemoryTransport::wait(std::chrono::nanoseconds timeout, unsigned channels) {
  std::unique_lock lock(bus_->mu_);
  bus_->cv_.wait_for(lock, timeout, [&] { return ready_locked(channels); });
}

bool InMemoryTransport::send_command(const CommandSample& c) {
  {
    std::lock_guard lock(bus_->mu_);
    if (!current_locked()) return false;
    bus_->commands_.push_back(c);
  }
  bus_->cv_.notify_all();
  return true;
}

bool InMemoryTransport::send_state(const StateSample& s) {
  {
    std::lock_guard lock(bus_->mu_);
    if (!current_locked()) return false;
    StateSample w = s;
    w.writer = incarnation_;
    bus_->deliver_state_locked(w);
  }
  bus_->cv_.notify_all();
  return true;
}

}  // namespace cefc::agent
