#include "dds/listener.hpp"

#include <dds/dds.h>

namespace cefc::dds {

struct DataListener::State {
  std::function<void()> fn;
  dds_listener_t* listener = nullptr;
};

namespace {
void on_data_available(dds_entity_t, void* arg) {
  auto* s = static_cast<std::function<void()>*>(arg);
  try {
    (*s)();
  } catch (...) {  // never into Cyclone's receive thread
  }
}
}  // namespace

DataListener::DataListener(const ReaderBase& reader, std::function<void()> on_data)
    : reader_(reader.handle()), state_(std::make_unique<State>()) {
  state_->fn = std::move(on_data);
  state_->listener = dds_create_listener(nullptr);
  dds_lset_data_available_arg(state_->listener, on_data_available, &state_->fn, true);
  const dds_return_t rc = dds_set_listener(reader_, state_->listener);
  if (rc < 0) {
    dds_delete_listener(state_->listener);
    throw_dds_error("set a data-available listener", rc);
  }
}

DataListener::~DataListener() {
  dds_set_listener(reader_, nullptr);  // waits for a callback in progress
  dds_delete_listener(state_->listener);
}

}  // namespace cefc::dds
