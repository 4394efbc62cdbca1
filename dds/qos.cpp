// cefc::dds::Qos over dds_qos_t, and the compile-time check that dds/types.hpp matches
// Cyclone's types and constants.
#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <type_traits>

#include "dds/dds.hpp"
#include "dds/qos_access.hpp"

namespace cefc::dds {

// The C++ types of dds.hpp are Cyclone's, value for value.
static_assert(std::is_same_v<InstanceHandle, dds_instance_handle_t>);
static_assert(std::is_same_v<EntityHandle, dds_entity_t>);
static_assert(std::is_same_v<ReturnCode, dds_return_t>);
static_assert(std::is_same_v<Time, dds_time_t>);
static_assert(std::is_same_v<AttachToken, dds_attach_t>);
static_assert(kRetOk == DDS_RETCODE_OK && kRetError == DDS_RETCODE_ERROR &&
              kRetBadParameter == DDS_RETCODE_BAD_PARAMETER && kRetTimeout == DDS_RETCODE_TIMEOUT &&
              kRetNotAllowedBySecurity == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
static_assert(kReadSample == DDS_READ_SAMPLE_STATE && kNotReadSample == DDS_NOT_READ_SAMPLE_STATE &&
              kNewView == DDS_NEW_VIEW_STATE && kNotNewView == DDS_NOT_NEW_VIEW_STATE &&
              kAliveInstance == DDS_ALIVE_INSTANCE_STATE &&
              kNotAliveDisposedInstance == DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE &&
              kNotAliveNoWritersInstance == DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE &&
              kAnyState == DDS_ANY_STATE);
static_assert(kDataAvailableStatus == DDS_DATA_AVAILABLE_STATUS &&
              kLivelinessChangedStatus == DDS_LIVELINESS_CHANGED_STATUS &&
              kPublicationMatchedStatus == DDS_PUBLICATION_MATCHED_STATUS &&
              kSubscriptionMatchedStatus == DDS_SUBSCRIPTION_MATCHED_STATUS);
static_assert(kInfinite.count() == DDS_INFINITY);

namespace {
dds_duration_t to_dds(Duration d) { return d == kInfinite ? DDS_INFINITY : d.count(); }
}  // namespace

// ---- Qos ----

Qos::Qos() : impl_(std::make_unique<Impl>()) {}
Qos::Qos(const Qos& other) : impl_(std::make_unique<Impl>()) {
  if (other.impl_) dds_copy_qos(impl_->q.get(), other.impl_->q.get());
}
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) {
    Qos tmp(other);
    impl_ = std::move(tmp.impl_);
  }
  return *this;
}
Qos::Qos(Qos&&) noexcept = default;
Qos& Qos::operator=(Qos&&) noexcept = default;
Qos::~Qos() = default;
Qos& Qos::reliable(Duration max_blocking) {
  dds_qset_reliability(QosAccess::get(*this), DDS_RELIABILITY_RELIABLE, to_dds(max_blocking));
  return *this;
}
Qos& Qos::best_effort() {
  dds_qset_reliability(QosAccess::get(*this), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::keep_last(std::int32_t depth) {
  if (depth < 1) {
    throw std::invalid_argument("cefc::dds::Qos::keep_last: depth " + std::to_string(depth) +
                                " must be >= 1");
  }
  dds_qset_history(QosAccess::get(*this), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::keep_all() {
  dds_qset_history(QosAccess::get(*this), DDS_HISTORY_KEEP_ALL, 0);
  return *this;
}
Qos& Qos::durability(Durability kind) {
  dds_qset_durability(QosAccess::get(*this), kind == Durability::kVolatile ? DDS_DURABILITY_VOLATILE
                                                              : DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::deadline(Duration period) {
  dds_qset_deadline(QosAccess::get(*this), to_dds(period));
  return *this;
}
Qos& Qos::liveliness(Liveliness kind, Duration lease) {
  dds_liveliness_kind_t k = DDS_LIVELINESS_AUTOMATIC;
  if (kind == Liveliness::kManualByParticipant) k = DDS_LIVELINESS_MANUAL_BY_PARTICIPANT;
  if (kind == Liveliness::kManualByTopic) k = DDS_LIVELINESS_MANUAL_BY_TOPIC;
  dds_qset_liveliness(QosAccess::get(*this), k, to_dds(lease));
  return *this;
}
Qos& Qos::resource_limits(std::int32_t max_instances, std::int32_t max_samples_per_instance) {
  if (max_instances < 1 || max_samples_per_instance < 1) {
    throw std::invalid_argument("cefc::dds::Qos::resource_limits: max_instances " + std::to_string(max_instances) +
                                ", max_samples_per_instance " + std::to_string(max_samples_per_instance) +
                                " (both must be >= 1)");
  }
  dds_qset_resource_limits(QosAccess::get(*this), max_instances * max_samples_per_instance, max_instances,
                           max_samples_per_instance);
  return *this;
}
Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ps;
  ps.reserve(names.size());
  for (const auto& n : names) ps.push_back(n.c_str());
  dds_qset_partition(QosAccess::get(*this), static_cast<uint32_t>(ps.size()), ps.data());
  return *this;
}
Qos Qos::lockstep() {
  Qos q;
  q.reliable(std::chrono::seconds(1)).keep_last(kLockstepDepth).durability(Durability::kVolatile);
  return q;
}
Qos Qos::realtime(Duration period) {
  Qos q;
  q.best_effort().keep_last(1).durability(Durability::kVolatile).deadline(2 * period);
  return q;
}

}  // namespace cefc::dds
