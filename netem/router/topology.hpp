// Names and addresses of one cefc-netem run. Robot i (0..robots-1) lives in namespace
// `cefc<RUN>_r<i>` with TUN `cefc<RUN>t<i>` (<= 15 chars: RUN is 1..6 of [0-9a-z], i <= 252)
// and address 10.213.<b>.<i+1>/24, b = a byte hashed from RUN. The subnet only has to be
// unique inside a namespace (every robot's namespace is its own IP stack), so two runs
// that hash to the same b do not collide; b only makes traces of different runs easy to
// tell apart.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace cefc::netem::router {

inline constexpr int kMaxRobots = 253;          ///< .1 .. .253 of the /24
inline constexpr std::size_t kMaxRunIdLength = 6;
inline constexpr int kDefaultMtu = 65000;       ///< Cyclone's 14720 B messages unfragmented

/// Throws std::invalid_argument naming `run` unless it is 1..6 chars of [0-9a-z].
void validate_run_id(std::string_view run);
/// 6 random hex digits.
std::string random_run_id();

struct Layout {
  std::string run;
  int robots = 0;

  /// Validates run and 2 <= robots <= kMaxRobots (throws std::invalid_argument).
  Layout(std::string run_id, int robot_count);

  std::string netns(int i) const;     ///< cefc<RUN>_r<i>
  std::string tun(int i) const;       ///< cefc<RUN>t<i>
  std::uint8_t subnet_byte() const;   ///< b of 10.213.b.0/24
  std::array<std::uint8_t, 4> address_bytes(int i) const;
  std::string address(int i) const;   ///< "10.213.b.<i+1>"
  std::string subnet() const;         ///< "10.213.b.0/24"
  /// The robot owning an IPv4 address (network byte order as in the header), if any.
  std::optional<int> robot_of(const std::uint8_t* ipv4) const;
};

/// "cefc<run>_r<i>" pattern check for cleanup: true for names any run could have made.
bool is_cefc_netns_name(std::string_view name);

}  // namespace cefc::netem::router
