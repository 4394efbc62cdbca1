// Readiness over DDS: each process of a run announces itself on its own topic cefc_Ready
// (idl/cefc.idl `Ready`, keyed by role and id; reliable, transient-local, keep-last 1 per
// instance, default partition), with the hash of the method it parsed
// (io/method_hash.hpp), and whoever needs to know reads it: the plant (its agents, other
// plants), the agents (who may replace a lost neighbour writer), `cefc run` and
// `cefc wait-ready` (the plant started and every agent). Transient-local: a reader that
// matches later still receives every announcement whose writer is alive, so no ready
// files and no relay between hosts are needed.
//
//   auto owner = announce_ready(participant, ReadyRole::kAgent, {i}, hash);  // keep it
//   auto plant = announce_ready(participant, ReadyRole::kPlant, robots, hash, false);
//   plant->start();                                 // the plant begins stepping
//   ReadyWatch w(participant, n);  w.poll();  w.missing_agents(n);  w.plant_ready();
//   w.announcers(ReadyRole::kAgent, 2);            // who announced robot 2, with hashes
//
// Identity: an announcer is the participant (GUID) whose writer sent it, as DDS matched
// that writer here; in the default partition any participant of the domain may announce
// any (role, id) -- what the plant does with two announcers of one robot is its rule
// (plant/plant.hpp). The watch's reader admits only roles 0 and 1 with ids 0..n, up to 8
// samples per (role, id) between two polls (dds/admission.hpp, resource limits): other
// keys cost nothing.
// Errors: the constructors throw std::runtime_error when Cyclone refuses an entity.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dds/dds.hpp"

namespace cefc::idl {

enum class ReadyRole : int { kPlant = 0, kAgent = 1 };

/// Topic name of the announcements.
inline constexpr const char* kReadyTopicName = "cefc_Ready";

/// The announcement's writer. The announcements stay visible to (late) readers while
/// this object lives; destroy it when the process ends (or let the participant go).
class ReadyAnnouncement {
 public:
  /// Announces (role, id) for each of `ids` now, with `method_hash` and `started`.
  ReadyAnnouncement(const dds::Participant& participant, ReadyRole role, std::vector<int> ids,
                    std::uint64_t method_hash, bool started = true);
  ~ReadyAnnouncement();
  ReadyAnnouncement(const ReadyAnnouncement&) = delete;
  ReadyAnnouncement& operator=(const ReadyAnnouncement&) = delete;
  /// Announces the same ids again with started = true. Throws std::runtime_error.
  void start();

 private:
  void write(bool started);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Announces (role, id) of each of `ids` on `participant` now; the owner keeps them alive.
std::unique_ptr<ReadyAnnouncement> announce_ready(const dds::Participant& participant, ReadyRole role,
                                                  std::vector<int> ids, std::uint64_t method_hash,
                                                  bool started = true);

/// One live announcement of a (role, id).
struct ReadyAnnouncer {
  dds::Guid participant{};            ///< the announcing participant (zero: not matched any more)
  dds::InstanceHandle writer = 0;     ///< its announcement writer, as matched here
  std::uint64_t method_hash = 0;
  bool started = false;
};

/// Collects announcements. poll() never blocks and never throws.
class ReadyWatch {
 public:
  /// n: the run's followers (agents 1..n, plants serving robots 0..n).
  ReadyWatch(const dds::Participant& participant, int n);
  ~ReadyWatch();
  ReadyWatch(const ReadyWatch&) = delete;
  ReadyWatch& operator=(const ReadyWatch&) = delete;

  /// Takes whatever arrived and forgets announcers whose writer is gone; returns how
  /// many (role, id, participant) announcements are new.
  int poll() noexcept;
  /// A plant announced that it started.
  bool plant_ready() const;
  bool agent_ready(int id) const;
  /// The ids of `ids` that have not announced, ascending.
  std::vector<int> missing_agents(const std::vector<int>& ids) const;
  /// The same for 1..n.
  std::vector<int> missing_agents(int n) const;
  /// The live announcers of (role, id), in the order they were first seen.
  std::vector<ReadyAnnouncer> announcers(ReadyRole role, int id) const;
  /// Whether `participant` announced (role, id) (and its writer is still matched).
  bool announced(const dds::Guid& participant, ReadyRole role, int id) const;
  /// Every announcement writer matched now has been heard (as of the last poll): no
  /// participant discovered so far has an announcement still on its way.
  bool all_heard() const;
  /// Announcements of another role or an id outside 0..n, dropped by the reader.
  std::int64_t foreign_announcements() const { return foreign_; }

 private:
  struct Entry {
    int role = 0, id = 0;
    ReadyAnnouncer a;
  };
  void prune_gone();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Entry> entries_;
  std::int64_t foreign_ = 0;
};

}  // namespace cefc::idl
