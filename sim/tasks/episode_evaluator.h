// Ravens-style reward of an episode's final object poses (reference/ravens-cliport-tasks.md §4), computed
// from the episode's goals alone so a simulator, a benchmark or a test can score any family:
//  - kStack (a): a block earns weight/N when its centre's xy lies inside the zone square and its bottom is at
//    a stack level k * level_height (within z_tolerance) with every level below it filled; one block per
//    level, any order (the instruction names none). Blocks side by side on the zone floor: only one counts.
//  - kPose (b, d): maximum one-to-one matching of objects to their allowed targets among the pairs within
//    pos_tolerance (xy) and, when yaw_tolerance > 0, within that yaw modulo the object's symmetry; each
//    matched object earns weight/N. z is not checked (Ravens 'pose').
//  - kZone (c): each target object earns weight/N_targets * (fraction of its sample points inside the zone
//    square, z <= 0.3 m); each excluded object costs weight/N_targets * (its fraction inside), so a wrong
//    letter in the zone costs exactly what a right one earns; the goal's reward is clamped to [0, weight].
//  - kCover (g): per set (roll, bowl, lid) weight/N when the roll is in the bowl and the lid rests on the
//    bowl's rim, half of that with the roll in and no lid, 0 for a lid on an empty bowl (see episode.h).
//  - kCarry (h): weight x (ends on the stand / 2) x (1 with every payload still on the tray, else 1/2), so a
//    tray on the stand whose cup slid off earns half, one end on the stand a quarter or half (episode.h).
// Sample points: 5 mm grid over each colliding box at mid-height (Ravens uses 2 cm over the bounding box).
//
// Frames: world; poses are the object frames of episode.h (bottom centre). Thread-safety: pure function.
#ifndef EXS2D_SIM_TASKS_EPISODE_EVALUATOR_H_
#define EXS2D_SIM_TASKS_EPISODE_EVALUATOR_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/tasks/episode.h"

namespace exs2d::sim::tasks {

inline constexpr double kSuccessReward = 0.99;  // Ravens' done() threshold.
inline constexpr double kZoneSampleSpacingM = 0.005;
inline constexpr double kZoneMaxHeightM = 0.3;

// The outcome for one object of one goal.
struct ObjectGoalResult {
  std::string goal_id;
  std::string object_id;
  std::string target_id;   // The zone, bowl, hole or stack level it was credited to; empty when none.
  bool satisfied = false;  // For an excluded object: true when it stayed out of the zone.
  double credit = 0.0;     // Reward contributed (negative for an excluded object inside the zone).
  std::string reason;      // Human-readable: distances, errors, tolerances.
};

struct EpisodeEvaluation {
  double reward = 0.0;   // In [0, 1].
  bool success = false;  // reward >= kSuccessReward.
  std::vector<ObjectGoalResult> details;
};

// Scores final_poses (object id -> world pose). Fixed objects missing from final_poses keep their initial
// pose; ids unknown to the episode are ignored (a simulator may report robot bodies too).
// INVALID_ARGUMENT: a movable object of a goal has no pose, a pose is not finite or its quaternion is zero,
// or the episode's goals name objects it does not hold.
absl::StatusOr<EpisodeEvaluation> EvaluateEpisode(const Episode& episode, const ObjectPoseMap& final_poses);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_EPISODE_EVALUATOR_H_
