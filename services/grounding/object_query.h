// Text ↔ ObjectRef for grounding: turns a detector query ("red block", "the left E hole", "letter E") into
// the attributes the classical backend matches, and an ObjectRef into the query a learned detector reads.
// Also the shared request checks and small helpers both backends use. Pure functions; thread-safe.
#ifndef EXS2D_SERVICES_GROUNDING_OBJECT_QUERY_H_
#define EXS2D_SERVICES_GROUNDING_OBJECT_QUERY_H_

#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/domain/subtask.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding {

// Parses colour words from `color_names`, category words (block/cube, bowl, zone/area, letter, kit, hole,
// piece/shape) and a label (a single letter, "letter X", or a word in `labels`, case-insensitive). Location
// words (left/right/top/bottom/middle) stay in `description`.
domain::ObjectRef ParseObjectQuery(absl::string_view text, const std::vector<std::string>& color_names,
                                   const std::vector<std::string>& labels);

// "red block", "E hole", "blue zone": the text a detector is asked for.
std::string ObjectRefToQuery(const domain::ObjectRef& ref);

// Fills empty category/colour/label fields of `ref` from its description.
domain::ObjectRef CompleteObjectRef(const domain::ObjectRef& ref, const std::vector<std::string>& color_names,
                                    const std::vector<std::string>& labels);

// INVALID_ARGUMENT when the request cannot be grounded: a pick or target that names nothing, a bad
// downsample factor (the observation is validated by the heightmap).
absl::Status ValidateGroundSubtaskRequest(const GroundSubtaskRequest& request);

// FAILED_PRECONDITION naming end_effector when the request's tool is a parallel gripper, for a backend whose
// model can only choose a suction point: `backend_reason` says which backend and why (it ends the message).
// Suction and kUnspecified (the backend's own default, suction) pass.
absl::Status RequireSuctionTool(const EndEffector& tool, absl::string_view backend_reason);

// DEADLINE_EXCEEDED naming `stage` once `deadline` has passed; CANCELLED naming it once the call that this
// thread serves was cancelled (its caller left), when a CallCancellation is installed.
absl::Status CheckDeadline(absl::Time deadline, absl::string_view stage);

// Installs, for this thread and the object's lifetime, how CheckDeadline learns that the call it serves was
// cancelled: the gRPC adapter wraps each backend call in one (`[&] { return context->IsCancelled(); }`), so
// every stage boundary where a backend already checks its deadline also stops work nobody waits for. Scopes
// nest; the probe must outlive the object. Not copyable.
class CallCancellation final {
 public:
  explicit CallCancellation(std::function<bool()> cancelled);
  ~CallCancellation();
  CallCancellation(const CallCancellation&) = delete;
  CallCancellation& operator=(const CallCancellation&) = delete;

  // True when a probe is installed on this thread and says the call was cancelled.
  static bool CurrentCallCancelled();

 private:
  std::function<bool()> cancelled_;
  const CallCancellation* outer_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_OBJECT_QUERY_H_
