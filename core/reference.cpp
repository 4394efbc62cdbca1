#include "core/reference.hpp"

#include <sstream>
#include <stdexcept>

namespace cefc::core {

ReferenceProfile::ReferenceProfile(std::vector<ReferenceSegment> segments)
    : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("reference: [] (at least one segment is required)");
  double prev = -std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < segments_.size(); ++j) {
    const auto& s = segments_[j];
    std::ostringstream where;
    where << "reference[" << j << "]";
    if (!is_finite(s.v)) throw std::invalid_argument(where.str() + ".v is not finite");
    if (!(s.until > prev)) {
      where << ".until = " << s.until << " (must be greater than the previous until, " << prev << ")";
      throw std::invalid_argument(where.str());
    }
    prev = s.until;
  }
}

}  // namespace cefc::core
