#include "services/subtask_generator/call_bounds.h"

#include "absl/strings/str_cat.h"

namespace exs2d::subtask {

absl::Status CallBounds::Check(absl::string_view what) const {
  if (IsCancelled()) return absl::CancelledError(absl::StrCat("the caller cancelled the call before ", what));
  if (absl::Now() >= deadline)
    return absl::DeadlineExceededError(absl::StrCat("deadline passed before ", what));
  return absl::OkStatus();
}

}  // namespace exs2d::subtask
