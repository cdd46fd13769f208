// Family (g) "roll-in-bowl-then-lid", the paper's real-world task g in simulation: 2-3 sets of a fixed bowl,
// a roll (an upright octagonal cylinder 4 cm across, 2.8 cm tall) and a flat octagonal lid (0.124 m
// across, 1 cm thick, placed at the bowl's yaw), each set in one colour of the split, all three lying apart
// on the table. Each roll goes into the bowl of its colour, then that bowl's lid goes on top: the DAG has one
// roll subtask per set and one lid subtask per set whose predecessor is that set's roll subtask. Reward: a
// kCover goal (episode.h), which reads the order from the final state (a lid on an empty bowl earns nothing
// for its set, a roll alone half). Max rounds 2N + 2.
//
// Physics decides whether a lid is on: it must rest on the bowl's walls (bottom within 5 mm of the 3.5 cm
// rim, tilt at most 5 degrees, centre within 2 cm); the roll's top stays 4 mm below the rim so a lid never
// rests on it. If a layout fails, a set is dropped (down to 2; a note says so).
//
// Thread-safety: stateless, safe from any thread. Errors: see TaskFamily::Generate.
#ifndef EXS2D_SIM_TASKS_ROLL_IN_BOWL_THEN_LID_H_
#define EXS2D_SIM_TASKS_ROLL_IN_BOWL_THEN_LID_H_

#include "sim/tasks/task_family.h"

namespace exs2d::sim::tasks {

class RollInBowlThenLid final : public TaskFamily {
 public:
  static constexpr absl::string_view kName = "roll-in-bowl-then-lid";
  static constexpr int kMinSets = 2;
  static constexpr int kMaxSets = 3;
  // Roll centre within this of the bowl centre (the bowl's inner apothem less the roll's half width is
  // 0.034 m, so any roll standing on the floor counts).
  static constexpr double kRollPosTolerance = 0.04;
  static constexpr double kLidPosTolerance = 0.02;
  static constexpr double kLidHeightTolerance = 0.005;
  static constexpr double kLidTiltTolerance = 5.0 * M_PI / 180.0;

  absl::string_view name() const override { return kName; }
  absl::StatusOr<Episode> Generate(const GenerateOptions& options) const override;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_ROLL_IN_BOWL_THEN_LID_H_
