// Readiness over DDS: each process of a run announces once that it can start, on its own
// topic cefc_Ready (idl/cefc.idl `Ready`, keyed by role and id; reliable, transient-local,
// keep-last 1 per instance, default partition), and whoever needs to know reads it: the
// plant (its agents), `cefc run` and `cefc wait-ready` (the plant and every agent).
// Transient-local: a reader that matches later still receives every announcement whose
// writer is alive, so no ready files and no relay between hosts are needed.
//
//   auto owner = announce_ready(participant, ReadyRole::kAgent, i);  // keep it alive
//   ReadyWatch w(participant);  w.poll();  w.missing_agents(n);  w.plant_ready();
//
// Errors: the constructors throw std::runtime_error when Cyclone refuses an entity.
#pragma once

#include <memory>
#include <set>
#include <vector>

#include "dds/dds.hpp"

namespace cefc::idl {

enum class ReadyRole : int { kPlant = 0, kAgent = 1 };

/// Topic name of the announcements.
inline constexpr const char* kReadyTopicName = "cefc_Ready";

/// The announcement's writer. The announcement stays visible to (late) readers while
/// this object lives; destroy it when the process ends (or let the participant go).
class ReadyAnnouncement {
 public:
  ReadyAnnouncement(const dds::Participant& participant, ReadyRole role, int id);
  ~ReadyAnnouncement();
  ReadyAnnouncement(const ReadyAnnouncement&) = delete;
  ReadyAnnouncement& operator=(const ReadyAnnouncement&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Announces (role, id) on `participant` now; the returned owner keeps it alive.
std::unique_ptr<ReadyAnnouncement> announce_ready(const dds::Participant& participant, ReadyRole role,
                                                  int id);

/// Collects announcements. poll() never blocks and never throws.
class ReadyWatch {
 public:
  explicit ReadyWatch(const dds::Participant& participant);
  ~ReadyWatch();
  ReadyWatch(const ReadyWatch&) = delete;
  ReadyWatch& operator=(const ReadyWatch&) = delete;

  /// Takes whatever arrived; returns how many new announcements.
  int poll() noexcept;
  bool plant_ready() const { return plant_; }
  bool agent_ready(int id) const { return agents_.count(id) != 0; }
  /// The ids of `ids` that have not announced, ascending.
  std::vector<int> missing_agents(const std::vector<int>& ids) const;
  /// The same for 1..n.
  std::vector<int> missing_agents(int n) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool plant_ = false;
  std::set<int> agents_;
};

}  // namespace cefc::idl
