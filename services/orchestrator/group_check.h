// Where the object of a simultaneity group whose members all pick it should lie after their round (the
// orchestrator's verification, task_runner.cc). Members that carry it (a tray by both handles) put it at the
// middle of their places. Members that fold it onto itself (a cloth by both near corners: each grounded
// action's place object is its pick object) leave it between the fold line, halfway from their grasps to
// their places, and the places: its centre three quarters of the way from the middle of the grasps to the
// middle of the places (a cloth folded in half).
//
// Frames and units: world xy, meters. Thread-safety: a pure function.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_GROUP_CHECK_H_
#define EXS2D_SERVICES_ORCHESTRATOR_GROUP_CHECK_H_

#include <vector>

namespace exs2d::orchestrator {

struct PointXy {
  double x_m = 0.0;
  double y_m = 0.0;
};

// One member's grounded grasp and planned release, and whether it lays its object onto itself.
struct GroupMemberMotion {
  PointXy pick;
  PointXy place;
  bool folds = false;
};

// The header's point for `members` (at least one); a fold only when every member folds.
PointXy SharedObjectCheckPoint(const std::vector<GroupMemberMotion>& members);

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_GROUP_CHECK_H_
