// DataListener: a callback on a reader's DATA_AVAILABLE, run by Cyclone on its receive
// thread the moment a sample is stored (dds_lset_data_available + dds_set_listener), so
// a data-driven loop needs no wake-up of a thread of its own.
// Inputs: the reader (must outlive the listener) and the callback (noexcept in spirit: an
// exception escaping it is caught and dropped, Cyclone's thread must not unwind).
// The callback may take from any reader and write to any writer; it must not block.
// The destructor removes the listener; Cyclone waits for a callback in progress to end,
// so once destroyed the callback is never running nor called again.
// Errors: the constructor throws std::runtime_error when Cyclone refuses the listener.
#pragma once

#include <functional>
#include <memory>

#include "dds/dds.hpp"

namespace cefc::dds {

class DataListener {
 public:
  DataListener(const ReaderBase& reader, std::function<void()> on_data);
  ~DataListener();
  DataListener(const DataListener&) = delete;
  DataListener& operator=(const DataListener&) = delete;

 private:
  struct State;
  EntityHandle reader_;
  std::unique_ptr<State> state_;
};

}  // namespace cefc::dds
