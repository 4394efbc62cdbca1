// The fingerprint of a scenario's method, so the processes of one run can tell that
// they parsed the same one (idl/ready.hpp: every readiness announcement carries it; the
// plant refuses to start beside an agent or a plant whose hash differs).
//
// method_text: one line "key=value" per key of the parameter table's method part
// (core/scenario_schema.hpp, Part::kMethod: the initial poses, the formation, the
// reference, the law and its gains, the reading, the limits, dt, the threshold and the
// fallback), list keys once per item ("formation[1].L=4"), values as value_text writes
// them (doubles in shortest round-trip form: two scenarios have the same text exactly
// when these values are equal bit for bit). The run part (duration, record, plant,
// network, seed, realtime rates) is left out: a process may legitimately be given its
// own (a plant's duration, an agent's network section).
// method_hash: the first 8 bytes of SHA-256(method_text), big-endian; hash_hex: as 16
// lowercase hex digits.
#pragma once

#include <cstdint>
#include <string>

#include "core/scenario.hpp"

namespace cefc::io {

std::string method_text(const core::Scenario& s);
/// hash_text(method_text(s)).
std::uint64_t method_hash(const core::Scenario& s);
/// The first 8 bytes of SHA-256(text), big-endian. Throws std::runtime_error when OpenSSL fails.
std::uint64_t hash_text(const std::string& text);
std::string hash_hex(std::uint64_t hash);

}  // namespace cefc::io
