#include "services/orchestrator/group_check.h"

#include <algorithm>

namespace exs2d::orchestrator {

PointXy SharedObjectCheckPoint(const std::vector<GroupMemberMotion>& members) {
  const bool fold = std::all_of(members.begin(), members.end(),
                                [](const GroupMemberMotion& member) { return member.folds; });
  const double place_share = fold ? 0.75 : 1.0;
  const double count = static_cast<double>(members.size());
  PointXy point;
  for (const GroupMemberMotion& member : members) {
    point.x_m += (place_share * member.place.x_m + (1.0 - place_share) * member.pick.x_m) / count;
    point.y_m += (place_share * member.place.y_m + (1.0 - place_share) * member.pick.y_m) / count;
  }
  return point;
}

}  // namespace exs2d::orchestrator
