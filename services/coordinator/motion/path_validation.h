// Dense collision check of a straight joint-space segment (or a polyline): states every `resolution_rad`
// (max-norm over joints, so no joint moves more than that between two checked states), both ends included.
// Used for the Cartesian (IK) segments and the synchronized straight moves, which do not go through OMPL.
//
// Thread-safety: pure functions over a const, thread-safe checker.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_PATH_VALIDATION_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_PATH_VALIDATION_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "common/robot/cell_collision_checker.h"

namespace exs2d::coordinator {

bool SegmentIsCollisionFree(const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from,
                            const Eigen::VectorXd& to, double resolution_rad);
bool PathIsCollisionFree(const robot::CellCollisionChecker& checker, const std::vector<Eigen::VectorXd>& path,
                         double resolution_rad);

// For error messages: the colliding body pairs ("left/held:block_red_0 / table") of the first state of the
// segment (sampled as SegmentIsCollisionFree does) that is in collision, joined by ", "; empty when none is.
std::string FirstContacts(const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, double resolution_rad);

// For typed failures (motion_failure.h): the first colliding body pair on the segment (sampled as
// SegmentIsCollisionFree does); nullopt when none.
std::optional<std::pair<std::string, std::string>> FirstContactPair(
    const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
    double resolution_rad);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_PATH_VALIDATION_H_
