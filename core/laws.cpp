#include "core/laws.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>

namespace cefc::core {
namespace {
void require_positive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream s;
    s << field << " = " << value << " (must be a finite number > 0)";
    throw std::invalid_argument(s.str());
  }
}
}  // namespace

void LawParams::validate() const {
  require_positive("law.k", k);
  if (kind == LawKind::kCoupled) require_positive("law.q", q);
  if (kind == LawKind::kAdaptive) require_positive("law.kd", kd);
  if (kind == LawKind::kMeet) {
    require_positive("law.beta", beta);
    require_positive("law.vtrack", vtrack);
  }
}

const char* to_string(LawKind kind) {
  switch (kind) {
    case LawKind::kBaseline: return "baseline";
    case LawKind::kCoupled: return "coupled";
    case LawKind::kAdaptive: return "adaptive";
    case LawKind::kMeet: return "meet";
  }
  return "?";
}

LawKind law_kind_from_string(const char* name) {
  if (std::strcmp(name, "baseline") == 0) return LawKind::kBaseline;
  if (std::strcmp(name, "coupled") == 0) return LawKind::kCoupled;
  if (std::strcmp(name, "adaptive") == 0) return LawKind::kAdaptive;
  if (std::strcmp(name, "meet") == 0) return LawKind::kMeet;
  throw std::invalid_argument(std::string("law.name = ") + name +
                              " (allowed: baseline | coupled | adaptive | meet)");
}

}  // namespace cefc::core
