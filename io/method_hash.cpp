#include "io/method_hash.hpp"

#include <openssl/evp.h>

#include <array>
#include <cstdio>
#include <stdexcept>

#include "core/scenario_schema.hpp"

namespace cefc::io {

namespace schema = core::schema;

std::string method_text(const core::Scenario& s) {
  std::string text;
  for (const schema::Param& p : schema::params()) {
    if (p.part != schema::Part::kMethod || p.get == nullptr) continue;
    schema::for_each_value(s, p, [&text](const std::string& key, const schema::Value& v) {
      text += key + "=" + schema::value_text(v) + "\n";
    });
  }
  return text;
}

std::uint64_t method_hash(const core::Scenario& s) { return hash_text(method_text(s)); }

std::uint64_t hash_text(const std::string& text) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int len = 0;
  if (EVP_Digest(text.data(), text.size(), md.data(), &len, EVP_sha256(), nullptr) != 1 || len < 8) {
    throw std::runtime_error("SHA-256 of the scenario's method failed (OpenSSL EVP_Digest)");
  }
  std::uint64_t h = 0;
  for (std::size_t i = 0; i < 8; ++i) h = (h << 8) | md[i];
  return h;
}

std::string hash_hex(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

}  // namespace cefc::io
