// Internal to dds/*.cpp: the dds_qos_t behind a cefc::dds::Qos (includes Cyclone's C
// header, which the public headers do not).
#pragma once

#include <dds/dds.h>

#include <memory>

#include "dds/dds.hpp"

namespace cefc::dds {

// Qos's hidden state.
struct Qos::Impl {
  struct Deleter {
    void operator()(dds_qos_t* q) const noexcept { dds_delete_qos(q); }
  };
  std::unique_ptr<dds_qos_t, Deleter> q{dds_create_qos()};
};
struct QosAccess {
  static const dds_qos_t* get(const Qos& q) noexcept { return q.impl_->q.get(); }
  static dds_qos_t* get(Qos& q) noexcept { return q.impl_->q.get(); }
};

}  // namespace cefc::dds
