#include "netem/router/topology.hpp"

#include <random>
#include <stdexcept>

namespace cefc::netem::router {

namespace {
bool is_id_char(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z'); }
}  // namespace

void validate_run_id(std::string_view run) {
  bool ok = !run.empty() && run.size() <= kMaxRunIdLength;
  for (char c : run) ok = ok && is_id_char(c);
  if (!ok)
    throw std::invalid_argument("--run \"" + std::string(run) +
                                "\": expected 1 to 6 characters of [0-9a-z]");
}

std::string random_run_id() {
  std::random_device rd;
  const unsigned v = rd() & 0xffffffu;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s(6, '0');
  for (int k = 0; k < 6; ++k) s[static_cast<std::size_t>(k)] = kHex[(v >> (4 * (5 - k))) & 0xf];
  return s;
}

Layout::Layout(std::string run_id, int robot_count) : run(std::move(run_id)), robots(robot_count) {
  validate_run_id(run);
  if (robots < 2 || robots > kMaxRobots)
    throw std::invalid_argument("--robots " + std::to_string(robots) + ": expected 2.." +
                                std::to_string(kMaxRobots));
}

std::string Layout::netns(int i) const { return "cefc" + run + "_r" + std::to_string(i); }
std::string Layout::tun(int i) const { return "cefc" + run + "t" + std::to_string(i); }

std::uint8_t Layout::subnet_byte() const {
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (char c : run) h = (h ^ static_cast<std::uint8_t>(c)) * 16777619u;
  return static_cast<std::uint8_t>(h & 0xffu);
}

std::array<std::uint8_t, 4> Layout::address_bytes(int i) const {
  return {10, 213, subnet_byte(), static_cast<std::uint8_t>(i + 1)};
}

std::string Layout::address(int i) const {
  return "10.213." + std::to_string(subnet_byte()) + "." + std::to_string(i + 1);
}

std::string Layout::subnet() const {
  return "10.213." + std::to_string(subnet_byte()) + ".0/24";
}

std::optional<int> Layout::robot_of(const std::uint8_t* a) const {
  if (a[0] != 10 || a[1] != 213 || a[2] != subnet_byte()) return std::nullopt;
  const int i = static_cast<int>(a[3]) - 1;
  if (i < 0 || i >= robots) return std::nullopt;
  return i;
}

bool is_cefc_netns_name(std::string_view name) {
  if (name.substr(0, 4) != "cefc") return false;
  const auto sep = name.find("_r", 4);
  if (sep == std::string_view::npos || sep == 4 || sep - 4 > kMaxRunIdLength) return false;
  for (std::size_t k = 4; k < sep; ++k)
    if (!is_id_char(name[k])) return false;
  const auto digits = name.substr(sep + 2);
  if (digits.empty()) return false;
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace cefc::netem::router
