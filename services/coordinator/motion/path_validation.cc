#include "services/coordinator/motion/path_validation.h"

#include <algorithm>
#include <cmath>

namespace exs2d::coordinator {

bool SegmentIsCollisionFree(const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from,
                            const Eigen::VectorXd& to, double resolution_rad) {
  const double span = (to - from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
  Eigen::VectorXd q(from.size());
  for (int i = 0; i <= steps; ++i) {
    q = from + (static_cast<double>(i) / steps) * (to - from);
    if (!checker.IsCollisionFree(q.data())) return false;
  }
  return true;
}

bool PathIsCollisionFree(const robot::CellCollisionChecker& checker, const std::vector<Eigen::VectorXd>& path,
                         double resolution_rad) {
  if (path.size() == 1) return checker.IsCollisionFree(path.front().data());
  for (size_t i = 1; i < path.size(); ++i) {
    if (!SegmentIsCollisionFree(checker, path[i - 1], path[i], resolution_rad)) return false;
  }
  return true;
}

}  // namespace exs2d::coordinator
