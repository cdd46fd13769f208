#include "services/coordinator/motion/motion_failure.h"

#include <array>

#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "common/robot/cell_collision_checker.h"

namespace exs2d::coordinator {
namespace {

constexpr std::array<std::pair<ActionPhase, absl::string_view>, 11> kPhaseNames = {{
    {ActionPhase::kUnknown, "unknown"},
    {ActionPhase::kPickHover, "hover"},
    {ActionPhase::kPickDescent, "descend"},
    {ActionPhase::kGrasp, "grasp"},
    {ActionPhase::kPickAscent, "lift"},
    {ActionPhase::kSecondPick, "second_pick"},
    {ActionPhase::kPlaceHover, "transport"},
    {ActionPhase::kPlaceDescent, "descend_to_place"},
    {ActionPhase::kRelease, "release"},
    {ActionPhase::kPlaceAscent, "retreat"},
    {ActionPhase::kPark, "park"},
}};

constexpr std::array<std::pair<Obstruction, absl::string_view>, 8> kObstructionNames = {{
    {Obstruction::kUnknown, "unknown"},
    {Obstruction::kOtherArm, "other_arm"},
    {Obstruction::kOwnArm, "own_arm"},
    {Obstruction::kSceneObject, "scene_object"},
    {Obstruction::kEnvironment, "environment"},
    {Obstruction::kSafetyEnvelope, "safety_envelope"},
    {Obstruction::kUnreachable, "unreachable"},
    {Obstruction::kNoPath, "no_path"},
}};

// The arm a body belongs to ("left/link3" -> "left"), empty for the table, boxes and the envelope.
std::string ArmOf(const std::string& body, const std::vector<std::string>& arm_names) {
  for (const std::string& arm : arm_names) {
    if (absl::StartsWith(body, absl::StrCat(arm, "/"))) return arm;
  }
  return "";
}

// One field per line; a line break inside a value would split it, so it becomes a space.
std::string Clean(const std::string& value) { return absl::StrReplaceAll(value, {{"\n", " "}}); }

}  // namespace

bool MotionFailure::at_pick() const {
  return phase == ActionPhase::kPickHover || phase == ActionPhase::kPickDescent ||
         phase == ActionPhase::kGrasp || phase == ActionPhase::kPickAscent;
}

bool MotionFailure::at_place() const {
  return phase == ActionPhase::kPlaceHover || phase == ActionPhase::kPlaceDescent ||
         phase == ActionPhase::kRelease || phase == ActionPhase::kPlaceAscent;
}

bool MotionFailure::operator==(const MotionFailure& other) const {
  return subtask_id == other.subtask_id && arm == other.arm && phase == other.phase &&
         against == other.against && body == other.body && obstacle == other.obstacle;
}

absl::string_view PhaseName(ActionPhase phase) {
  for (const auto& [value, name] : kPhaseNames) {
    if (value == phase) return name;
  }
  return "unknown";
}

absl::string_view ObstructionName(Obstruction against) {
  for (const auto& [value, name] : kObstructionNames) {
    if (value == against) return name;
  }
  return "unknown";
}

std::string DescribeMotionFailure(const MotionFailure& failure) {
  std::string text = absl::StrCat(failure.arm.empty() ? "an arm" : failure.arm, " at ",
                                  PhaseName(failure.phase), " against ", ObstructionName(failure.against));
  if (!failure.obstacle.empty()) absl::StrAppend(&text, " ", failure.obstacle);
  if (!failure.body.empty()) absl::StrAppend(&text, " (", failure.body, ")");
  return text;
}

MotionFailure FailureFromContact(const std::string& body_a, const std::string& body_b,
                                 const std::vector<std::string>& arm_names,
                                 const std::set<std::string>& acting_arms,
                                 const std::set<std::string>& scene_names) {
  const std::string arm_a = ArmOf(body_a, arm_names);
  const std::string arm_b = ArmOf(body_b, arm_names);
  // The failing arm: an acting one if either body is an acting arm's, else whichever arm is involved.
  bool a_fails = !arm_a.empty();
  if (acting_arms.count(arm_a) == 0 && acting_arms.count(arm_b) > 0) a_fails = false;
  if (arm_a.empty() && !arm_b.empty()) a_fails = false;
  MotionFailure failure;
  failure.arm = a_fails ? arm_a : arm_b;
  failure.body = a_fails ? body_a : body_b;
  failure.obstacle = a_fails ? body_b : body_a;
  const std::string obstacle_arm = ArmOf(failure.obstacle, arm_names);
  if (!obstacle_arm.empty()) {
    failure.against = obstacle_arm == failure.arm ? Obstruction::kOwnArm : Obstruction::kOtherArm;
  } else if (failure.obstacle == robot::kSafetyEnvelopeBody) {
    failure.against = Obstruction::kSafetyEnvelope;
  } else if (scene_names.count(failure.obstacle) > 0) {
    failure.against = Obstruction::kSceneObject;
  } else {
    failure.against = Obstruction::kEnvironment;
  }
  return failure;
}

absl::Status WithMotionFailure(absl::Status status, const MotionFailure& failure) {
  if (status.ok()) return status;
  const std::string payload = absl::StrJoin(
      {Clean(failure.subtask_id), Clean(failure.arm), std::string(PhaseName(failure.phase)),
       std::string(ObstructionName(failure.against)), Clean(failure.body), Clean(failure.obstacle)},
      "\n");
  status.SetPayload(kMotionFailureUrl, absl::Cord(payload));
  return status;
}

std::optional<MotionFailure> MotionFailureFromStatus(const absl::Status& status) {
  const auto payload = status.GetPayload(kMotionFailureUrl);
  if (!payload.has_value()) return std::nullopt;
  std::vector<std::string> fields = absl::StrSplit(std::string(*payload), '\n');
  if (fields.size() != 6) return std::nullopt;
  MotionFailure failure;
  failure.subtask_id = fields[0];
  failure.arm = fields[1];
  for (const auto& [value, name] : kPhaseNames) {
    if (name == fields[2]) failure.phase = value;
  }
  for (const auto& [value, name] : kObstructionNames) {
    if (name == fields[3]) failure.against = value;
  }
  failure.body = fields[4];
  failure.obstacle = fields[5];
  return failure;
}

}  // namespace exs2d::coordinator
