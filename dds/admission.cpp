#include "dds/admission.hpp"

#include <dds/dds.h>

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>

#include "dds/dds.hpp"

namespace cefc::dds {
namespace {

// Cyclone's filter: the sample (deserialised) and its info (publication_handle = the
// writer's instance handle as matched here).
bool filter(const void* sample, const dds_sample_info_t* info, void* arg) {
  return static_cast<Admission*>(arg)->admit_sample(sample, info->publication_handle);
}

}  // namespace

Admission::Admission(std::vector<int> ids) : ids_(std::move(ids)), pin_(ids_.size(), 0) {
  for (const int id : ids_) {
    if (id < 0) throw std::invalid_argument("cefc::dds::Admission: id " + std::to_string(id) + " (must be >= 0)");
  }
}

void Admission::attach(const TopicBase& topic, KeyOf key) {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    key_ = key;
  }
  dds_topic_filter f{};
  f.mode = DDS_TOPIC_FILTER_SAMPLE_SAMPLEINFO_ARG;
  f.f.sample_sampleinfo_arg = &filter;
  f.arg = this;
  const dds_return_t rc = dds_set_topic_filter_extended(topic.handle(), &f);
  if (rc != DDS_RETCODE_OK) throw_dds_error("set the admission filter of topic \"" + topic.name() + "\"", rc);
}

void Admission::pin(int id, InstanceHandle writer) {
  const std::lock_guard<std::mutex> lock(mu_);
  const auto at = std::find(ids_.begin(), ids_.end(), id);
  if (at != ids_.end()) pin_[static_cast<std::size_t>(at - ids_.begin())] = writer;
}

InstanceHandle Admission::pinned(int id) const {
  const std::lock_guard<std::mutex> lock(mu_);
  const auto at = std::find(ids_.begin(), ids_.end(), id);
  return at == ids_.end() ? 0 : pin_[static_cast<std::size_t>(at - ids_.begin())];
}

bool Admission::admit_sample(const void* sample, InstanceHandle writer) noexcept {
  KeyOf key = nullptr;
  {
    const std::lock_guard<std::mutex> lock(mu_);
    key = key_;
  }
  return admit(key != nullptr ? key(sample) : -1, writer);
}

bool Admission::admit(int id, InstanceHandle writer) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  const auto at = std::find(ids_.begin(), ids_.end(), id);
  if (at == ids_.end()) {
    ++foreign_ids_;
    return false;
  }
  const InstanceHandle pinned = pin_[static_cast<std::size_t>(at - ids_.begin())];
  if (pinned == 0 || pinned == writer) return true;
  // Counted per (writer, id); writers beyond the table share writer 0's entry.
  InstanceHandle w = writer;
  if (std::find(drop_writers_.begin(), drop_writers_.end(), writer) == drop_writers_.end()) {
    if (drop_writers_.size() < kMaxDropWriters) {
      drop_writers_.push_back(writer);
    } else {
      w = 0;
    }
  }
  auto d = std::find_if(drops_.begin(), drops_.end(), [&](const Drop& x) { return x.writer == w && x.id == id; });
  if (d == drops_.end()) {
    drops_.push_back(Drop{w, id, 0});
    d = std::prev(drops_.end());
  }
  ++d->count;
  return false;
}

std::vector<Admission::Drop> Admission::take_drops() {
  const std::lock_guard<std::mutex> lock(mu_);
  std::vector<Drop> out;
  out.swap(drops_);
  drop_writers_.clear();
  return out;
}

std::int64_t Admission::take_foreign_ids() {
  const std::lock_guard<std::mutex> lock(mu_);
  const std::int64_t n = foreign_ids_;
  foreign_ids_ = 0;
  return n;
}

}  // namespace cefc::dds
