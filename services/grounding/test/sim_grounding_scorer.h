// Scores one grounding answer against the simulator's ground truth (the only place the bench reads it):
//  - pick: the pick point's xy lies inside the true object's footprint (its colliding boxes at its current
//    pose);
//  - place: the picked object, moved the way the answer moves it (turned about the suction point by
//    place_yaw - pick_yaw, bottom at place.z - object_height_m), meets the family's own goal tolerance
//    (docs/architecture.md §5, tasks::EvaluateEpisode: stack zone and level, bowl 5 cm, letter inside the zone, kit 1 cm
//    and 15 degrees modulo symmetry). For a stack the block must also stand over the block below it (centre
//    within a quarter of its side, 1 cm), or physics may topple it; the families' metric does not check that.
//
// Frames: world, SI. Thread-safety: pure function.
#ifndef EXS2D_SERVICES_GROUNDING_TEST_SIM_GROUNDING_SCORER_H_
#define EXS2D_SERVICES_GROUNDING_TEST_SIM_GROUNDING_SCORER_H_

#include <string>

#include <Eigen/Core>

#include "common/domain/scene.h"
#include "sim/tasks/episode.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding::testing {

struct SubtaskScore {
  bool pick_ok = false;
  bool place_ok = false;
  std::string reason;            // Why it failed (empty when both are right).
  domain::Se2Pose moved_pose;    // Where the answer puts the picked object's frame.
  double moved_z_m = 0.0;
};

// `poses` are the current object poses (all objects); `truth` the subtask's ground-truth target.
SubtaskScore ScoreGrounding(const sim::tasks::Episode& episode,
                            const sim::tasks::ObjectPoseMap& poses,
                            const sim::tasks::PlaceTarget& truth, const GroundingResult& result);

// Whether world point `p` lies inside `object`'s colliding boxes at `pose`, grown by margin_m.
bool PointOnFootprint(const sim::tasks::TaskObject& object, const sim::tasks::ObjectPose3& pose,
                      const Eigen::Vector2d& p, double margin_m);

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_TEST_SIM_GROUNDING_SCORER_H_
