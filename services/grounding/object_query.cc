#include "services/grounding/object_query.h"

#include <cctype>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;

std::vector<std::string> Tokens(absl::string_view text) {
  std::vector<std::string> out;
  for (absl::string_view piece : absl::StrSplit(text, absl::ByAnyChar(" \t,.;:!?\"'()-_"), absl::SkipEmpty())) {
    out.emplace_back(piece);
  }
  return out;
}

bool CategoryFromWord(const std::string& word, ObjectCategory* category) {
  static const std::pair<const char*, ObjectCategory> kWords[] = {
      {"block", ObjectCategory::kBlock},   {"blocks", ObjectCategory::kBlock},  {"cube", ObjectCategory::kBlock},
      {"cubes", ObjectCategory::kBlock},   {"bowl", ObjectCategory::kBowl},     {"bowls", ObjectCategory::kBowl},
      {"zone", ObjectCategory::kZone},     {"zones", ObjectCategory::kZone},    {"area", ObjectCategory::kZone},
      {"letter", ObjectCategory::kLetter}, {"letters", ObjectCategory::kLetter}, {"kit", ObjectCategory::kKit},
      {"hole", ObjectCategory::kKitHole},  {"holes", ObjectCategory::kKitHole}, {"piece", ObjectCategory::kKitPiece},
      {"pieces", ObjectCategory::kKitPiece}, {"shape", ObjectCategory::kKitPiece},
  };
  for (const auto& [w, c] : kWords) {
    if (word == w) {
      *category = c;
      return true;
    }
  }
  return false;
}

bool RefIsEmpty(const domain::ObjectRef& ref) {
  return ref.category == ObjectCategory::kUnknown && ref.color.empty() && ref.label.empty() &&
         ref.description.empty() && ref.object_id.empty();
}

}  // namespace

domain::ObjectRef ParseObjectQuery(absl::string_view text, const std::vector<std::string>& color_names,
                                   const std::vector<std::string>& labels) {
  domain::ObjectRef ref;
  ref.description = std::string(text);
  const std::vector<std::string> raw = Tokens(text);
  bool label_from_letter_word = false;
  for (size_t i = 0; i < raw.size(); ++i) {
    const std::string word = absl::AsciiStrToLower(raw[i]);
    ObjectCategory category;
    if (CategoryFromWord(word, &category)) {
      // "kit hole" / "kit piece": the more specific word wins over "kit".
      if (!(category == ObjectCategory::kKit && ref.category != ObjectCategory::kUnknown)) {
        if (ref.category == ObjectCategory::kUnknown || ref.category == ObjectCategory::kKit ||
            category != ObjectCategory::kKit) {
          ref.category = category;
        }
      }
      if (category == ObjectCategory::kLetter && i + 1 < raw.size() && raw[i + 1].size() == 1 &&
          std::isalpha(static_cast<unsigned char>(raw[i + 1][0]))) {
        ref.label = absl::AsciiStrToUpper(raw[i + 1]);
        label_from_letter_word = true;
        ++i;
      }
      continue;
    }
    bool matched = false;
    for (const std::string& color : color_names) {
      if (word == color) {
        ref.color = color;
        matched = true;
        break;
      }
    }
    if (matched) continue;
    if (!label_from_letter_word && raw[i].size() == 1 && std::isupper(static_cast<unsigned char>(raw[i][0]))) {
      ref.label = raw[i];
      continue;
    }
    for (const std::string& label : labels) {
      if (label.size() > 1 && word == absl::AsciiStrToLower(label)) {
        ref.label = label;
        break;
      }
    }
  }
  return ref;
}

std::string ObjectRefToQuery(const domain::ObjectRef& ref) {
  std::vector<std::string> words;
  if (!ref.color.empty()) words.push_back(ref.color);
  if (!ref.label.empty()) words.push_back(ref.label);
  switch (ref.category) {
    case ObjectCategory::kKitHole:
      words.push_back("hole");
      break;
    case ObjectCategory::kKitPiece:
      if (ref.label.empty()) words.push_back("piece");
      break;
    case ObjectCategory::kUnknown:
      break;
    default:
      if (!(ref.category == ObjectCategory::kLetter && !ref.label.empty())) {
        words.emplace_back(domain::CategoryName(ref.category));
      }
  }
  if (words.empty()) return ref.description;
  return absl::StrJoin(words, " ");
}

domain::ObjectRef CompleteObjectRef(const domain::ObjectRef& ref, const std::vector<std::string>& color_names,
                                    const std::vector<std::string>& labels) {
  domain::ObjectRef out = ref;
  if (ref.description.empty()) return out;
  const domain::ObjectRef parsed = ParseObjectQuery(ref.description, color_names, labels);
  if (out.category == ObjectCategory::kUnknown) out.category = parsed.category;
  if (out.color.empty()) out.color = parsed.color;
  if (out.label.empty()) out.label = parsed.label;
  return out;
}

absl::Status ValidateGroundSubtaskRequest(const GroundSubtaskRequest& request) {
  if (RefIsEmpty(request.subtask.pick)) {
    return absl::InvalidArgumentError(
        absl::StrCat("subtask \"", request.subtask.id, "\" pick names no object (category, colour, label and "
                     "description are all empty)"));
  }
  if (RefIsEmpty(request.subtask.target)) {
    return absl::InvalidArgumentError(
        absl::StrCat("subtask \"", request.subtask.id, "\" target names no object (category, colour, label and "
                     "description are all empty)"));
  }
  if (request.affordance_downsample < 1 || request.affordance_downsample > 64) {
    return absl::InvalidArgumentError(absl::StrCat("affordance_downsample must be in 1..64, got ",
                                                   request.affordance_downsample));
  }
  return absl::OkStatus();
}

absl::Status RequireSuctionTool(const EndEffector& tool, absl::string_view backend_reason) {
  if (tool.kind != EndEffectorKind::kParallelGripper) return absl::OkStatus();
  return absl::FailedPreconditionError(
      absl::StrCat("end_effector: the cell's arms hold with a parallel gripper, but ", backend_reason,
                   "; ground this cell with the classical backend, which chooses grasps for fingers"));
}

namespace {
thread_local const CallCancellation* current_cancellation = nullptr;
}  // namespace

CallCancellation::CallCancellation(std::function<bool()> cancelled)
    : cancelled_(std::move(cancelled)), outer_(current_cancellation) {
  current_cancellation = this;
}

CallCancellation::~CallCancellation() { current_cancellation = outer_; }

bool CallCancellation::CurrentCallCancelled() {
  return current_cancellation != nullptr && current_cancellation->cancelled_ &&
         current_cancellation->cancelled_();
}

absl::Status CheckDeadline(absl::Time deadline, absl::string_view stage) {
  if (absl::Now() >= deadline) {
    return absl::DeadlineExceededError(absl::StrCat("grounding deadline passed before ", stage));
  }
  if (CallCancellation::CurrentCallCancelled()) {
    return absl::CancelledError(absl::StrCat("the call was cancelled before ", stage));
  }
  return absl::OkStatus();
}

absl::string_view MaskModeName(MaskMode mode) {
  switch (mode) {
    case MaskMode::kAdaptive:
      return "adaptive";
    case MaskMode::kFixed:
      return "fixed";
    case MaskMode::kNone:
      return "none";
  }
  return "adaptive";
}

absl::StatusOr<MaskMode> ParseMaskMode(absl::string_view name) {
  if (name == "adaptive") return MaskMode::kAdaptive;
  if (name == "fixed") return MaskMode::kFixed;
  if (name == "none") return MaskMode::kNone;
  return absl::InvalidArgumentError(absl::StrCat("unknown mask mode \"", name, "\"; expected adaptive, fixed or none"));
}

}  // namespace exs2d::grounding
