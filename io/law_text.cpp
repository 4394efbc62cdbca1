#include "io/law_text.hpp"

#include <vector>

#include "runtime/format.hpp"

namespace cefc::io {
namespace {

struct Param {
  const char* label;  // in law_label: "q=5"
  const char* gain;   // in law_gains: "q = 5"
  double value;
};

std::vector<Param> own_params(const core::LawParams& law) {
  switch (law.kind) {
    case core::LawKind::kCoupled: return {{"q", "q", law.q}};
    case core::LawKind::kAdaptive: return {{"kd", "k_d", law.kd}};
    case core::LawKind::kMeet: return {{"beta", "beta", law.beta}, {"vtrack", "v_track", law.vtrack}};
    case core::LawKind::kMeetDelay:
      if (law.schedule) return {{"vtrack", "v_track", law.vtrack}};
      return {{"beta", "beta", law.beta}, {"vtrack", "v_track", law.vtrack}};
    case core::LawKind::kBaseline: break;
  }
  return {};
}

}  // namespace

std::string law_gains(const core::LawParams& law) {
  std::string s;
  for (const Param& p : own_params(law)) s.append(p.gain).append(" = ").append(runtime::format_g(p.value, 4)).append(", ");
  return s.append("k = ").append(runtime::format_g(law.k, 4));
}

std::string law_label(const core::LawParams& law) {
  std::string s = core::to_string(law.kind);
  for (const Param& p : own_params(law)) s.append(" ").append(p.label).append("=").append(runtime::format_g(p.value, 6));
  return s;
}

}  // namespace cefc::io
