// Input checks shared by the fits (internal to core/geometry; not an API).
#pragma once

#include <Eigen/Core>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"

namespace omni::detail {

/// Throws InvalidArgument naming `who` if there are fewer than `min_count` points or a point is
/// not finite (naming its index and value).
template <typename Vec>
void require_points(const std::vector<Vec>& points, size_t min_count, const std::string& who) {
  if (points.size() < min_count) {
    std::ostringstream msg;
    msg << who << ": needs at least " << min_count << " points, got " << points.size();
    throw InvalidArgument(msg.str());
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      std::ostringstream msg;
      msg << who << ": point " << i << " is not finite (" << points[i].transpose() << ")";
      throw InvalidArgument(msg.str());
    }
  }
}

}  // namespace omni::detail
