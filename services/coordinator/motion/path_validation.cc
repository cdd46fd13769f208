#include "services/coordinator/motion/path_validation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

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

std::string FirstContacts(const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, double resolution_rad) {
  const double span = (to - from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::VectorXd q = from + (static_cast<double>(i) / steps) * (to - from);
    absl::StatusOr<robot::CollisionReport> report = checker.Check(q, true);
    if (!report.ok()) return std::string(report.status().message());
    if (!report->in_collision()) continue;
    std::vector<std::string> pairs;
    for (const robot::CollisionContact& contact : report->contacts) {
      pairs.push_back(absl::StrCat(contact.body_a, " / ", contact.body_b));
    }
    return absl::StrJoin(pairs, ", ");
  }
  return "";
}

std::optional<std::pair<std::string, std::string>> FirstContactPair(
    const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
    double resolution_rad) {
  const double span = (to - from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
  for (int i = 0; i <= steps; ++i) {
    absl::StatusOr<robot::CollisionReport> report =
        checker.Check(from + (static_cast<double>(i) / steps) * (to - from), true);
    if (!report.ok() || !report->in_collision() || report->contacts.empty()) continue;
    return std::make_pair(report->contacts[0].body_a, report->contacts[0].body_b);
  }
  return std::nullopt;
}

}  // namespace exs2d::coordinator
