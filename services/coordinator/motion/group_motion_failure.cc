#include "services/coordinator/motion/group_motion_failure.h"

#include <utility>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"

namespace exs2d::coordinator {
namespace {

// One field per line; a line break inside a value would split it, so it becomes a space.
std::string Clean(const std::string& value) { return absl::StrReplaceAll(value, {{"\n", " "}}); }

}  // namespace

absl::Status GroupMotionError(const GroupMotionFailure& failure) {
  absl::Status status(
      absl::StatusCode::kFailedPrecondition,
      absl::StrCat("simultaneity group \"", failure.group, "\" (", absl::StrJoin(failure.assignment, " + "),
                   ") cannot run together: phase ", failure.phase, ", arm ", failure.arm, " against ",
                   failure.against, failure.detail.empty() ? "" : " (", failure.detail,
                   failure.detail.empty() ? "" : ")",
                   "; a group is never split into single actions or relayed"));
  return WithGroupMotionFailure(std::move(status), failure);
}

absl::Status WithGroupMotionFailure(absl::Status status, const GroupMotionFailure& failure) {
  const std::string payload =
      absl::StrJoin({Clean(failure.group), Clean(absl::StrJoin(failure.assignment, ",")),
                     Clean(failure.phase), Clean(failure.arm), Clean(failure.against), Clean(failure.detail),
                     std::string(failure.lasting ? "lasting" : "")},
                    "\n");
  status.SetPayload(kGroupMotionFailureUrl, absl::Cord(payload));
  return status;
}

std::optional<GroupMotionFailure> GroupMotionFailureFromStatus(const absl::Status& status) {
  const auto payload = status.GetPayload(kGroupMotionFailureUrl);
  if (!payload.has_value()) return std::nullopt;
  std::vector<std::string> fields = absl::StrSplit(std::string(*payload), '\n');
  if (fields.size() != 7) return std::nullopt;
  GroupMotionFailure failure;
  failure.group = fields[0];
  if (!fields[1].empty()) failure.assignment = absl::StrSplit(fields[1], ',');
  failure.phase = fields[2];
  failure.arm = fields[3];
  failure.against = fields[4];
  failure.detail = fields[5];
  failure.lasting = fields[6] == "lasting";
  return failure;
}

}  // namespace exs2d::coordinator
