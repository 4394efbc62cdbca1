// The value types of the cefc::dds layer (dds/dds.hpp): durations, handles, return
// codes, sample metadata and states, status counters, state and status masks, GUIDs and
// the opaque type descriptor. Plain C++: no Cyclone header; dds/qos.cpp checks at
// compile time that every constant and type equals Cyclone's (DDS_* in the comments).
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

namespace cefc::dds {

using Duration = std::chrono::nanoseconds;
/// An instance or publication handle (Cyclone's dds_instance_handle_t).
using InstanceHandle = std::uint64_t;
/// An entity handle (Cyclone's dds_entity_t): > 0 valid.
using EntityHandle = std::int32_t;
/// A source timestamp [ns since the epoch, CLOCK_REALTIME of the writer].
using Time = std::int64_t;
/// What a WaitSet returns for an attached entity that triggered.
using AttachToken = std::intptr_t;
/// The result of a data-path call: >= 0 success (or a count), < 0 an error code.
using ReturnCode = std::int32_t;
inline constexpr ReturnCode kRetOk = 0;                     ///< DDS_RETCODE_OK
inline constexpr ReturnCode kRetError = -1;                 ///< DDS_RETCODE_ERROR
inline constexpr ReturnCode kRetBadParameter = -3;          ///< DDS_RETCODE_BAD_PARAMETER
inline constexpr ReturnCode kRetTimeout = -10;              ///< DDS_RETCODE_TIMEOUT
inline constexpr ReturnCode kRetNotAllowedBySecurity = -13; ///< DDS_RETCODE_NOT_ALLOWED_BY_SECURITY

/// Sample, view and instance states (DDS 1.4 2.2.2.5.1).
enum class SampleState : std::uint8_t { kRead, kNotRead };
enum class ViewState : std::uint8_t { kNew, kNotNew };
enum class InstanceState : std::uint8_t { kAlive, kNotAliveDisposed, kNotAliveNoWriters };

/// Which samples a take/read or a ReadCondition selects: an OR of one or more bits per
/// group (none of a group: any of it). The bits are Cyclone's DDS_*_STATE values.
using StateMask = std::uint32_t;
inline constexpr StateMask kReadSample = 1u;
inline constexpr StateMask kNotReadSample = 2u;
inline constexpr StateMask kNewView = 4u;
inline constexpr StateMask kNotNewView = 8u;
inline constexpr StateMask kAliveInstance = 16u;
inline constexpr StateMask kNotAliveDisposedInstance = 32u;
inline constexpr StateMask kNotAliveNoWritersInstance = 64u;
inline constexpr StateMask kAnySampleState = kReadSample | kNotReadSample;
inline constexpr StateMask kAnyViewState = kNewView | kNotNewView;
inline constexpr StateMask kAnyInstanceState =
    kAliveInstance | kNotAliveDisposedInstance | kNotAliveNoWritersInstance;
inline constexpr StateMask kAnyState = kAnySampleState | kAnyViewState | kAnyInstanceState;

/// Which statuses make an entity trigger in a waitset (Cyclone's DDS_*_STATUS bits).
using StatusMask = std::uint32_t;
inline constexpr StatusMask kDataAvailableStatus = 1u << 8;         ///< DDS_DATA_AVAILABLE_STATUS
inline constexpr StatusMask kLivelinessChangedStatus = 1u << 10;    ///< DDS_LIVELINESS_CHANGED_STATUS
inline constexpr StatusMask kPublicationMatchedStatus = 1u << 11;   ///< DDS_PUBLICATION_MATCHED_STATUS
inline constexpr StatusMask kSubscriptionMatchedStatus = 1u << 12;  ///< DDS_SUBSCRIPTION_MATCHED_STATUS

/// Per-sample metadata.
struct SampleInfo {
  bool valid_data = false;           ///< false: only the key fields are set (dispose, unregister)
  SampleState sample_state = SampleState::kNotRead;
  ViewState view_state = ViewState::kNew;
  InstanceState instance_state = InstanceState::kAlive;
  Time source_timestamp = 0;         ///< [ns, CLOCK_REALTIME of the writer]
  InstanceHandle instance_handle = 0;
  InstanceHandle publication_handle = 0;  ///< the writer, as matched locally
};

/// Status counters (DDS 1.4 2.2.4.1): total_count since creation, *_change since the
/// last read of the status (reading resets the changes).
struct PublicationMatchedStatus {
  std::uint32_t total_count = 0;
  std::int32_t total_count_change = 0;
  std::uint32_t current_count = 0;  ///< readers matched now
  std::int32_t current_count_change = 0;
  InstanceHandle last_subscription_handle = 0;
};
struct SubscriptionMatchedStatus {
  std::uint32_t total_count = 0;
  std::int32_t total_count_change = 0;
  std::uint32_t current_count = 0;  ///< writers matched now
  std::int32_t current_count_change = 0;
  InstanceHandle last_publication_handle = 0;
};
/// Offered (writer) or requested (reader) deadline missed.
struct DeadlineMissedStatus {
  std::uint32_t total_count = 0;
  std::int32_t total_count_change = 0;
  InstanceHandle last_instance_handle = 0;
};
struct LivelinessLostStatus {
  std::uint32_t total_count = 0;
  std::int32_t total_count_change = 0;
};
struct LivelinessChangedStatus {
  std::uint32_t alive_count = 0;      ///< matched writers alive now
  std::uint32_t not_alive_count = 0;  ///< matched writers whose liveliness was lost
  std::int32_t alive_count_change = 0;
  std::int32_t not_alive_count_change = 0;
  InstanceHandle last_publication_handle = 0;
};
struct SampleLostStatus {
  std::uint32_t total_count = 0;
  std::int32_t total_count_change = 0;
};

inline constexpr Duration kInfinite{INT64_MAX};  ///< DDS_INFINITY
/// Most samples one take/read call moves (buffers of pointers live on the stack).
inline constexpr std::size_t kMaxBatch = 32;
/// Samples per loan of the take loop (Reader::take_each): a step brings one or two per
/// reader, and a full loan takes again.
inline constexpr std::size_t kTakeBatch = 8;

/// Throws std::runtime_error("cefc::dds: cannot <what>: <dds_strretcode(rc)> (rc)").
[[noreturn]] void throw_dds_error(const std::string& what, ReturnCode rc);
/// dds_strretcode as a std::string.
std::string retcode_text(ReturnCode rc);

/// A DDS GUID (16 bytes: a 12-byte participant prefix, then the entity id).
using Guid = std::array<std::uint8_t, 16>;
/// A participant in the logs: its GUID prefix (the first 12 bytes) as 24 hex digits.
std::string guid_text(const Guid& g);

/// An idlc-generated type descriptor (the address of a `<module>_<type>_desc`), made
/// in idl/ where the generated header is included. Opaque here.
class TypeDescriptor {
 public:
  explicit constexpr TypeDescriptor(const void* generated) noexcept : p_(generated) {}
  const void* get() const noexcept { return p_; }

 private:
  const void* p_;
};

}  // namespace cefc::dds
