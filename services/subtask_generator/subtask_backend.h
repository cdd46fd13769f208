// The subtask generator's backend interface (VL-SubGen, docs/architecture.md §1 step 1): turns an
// observation, the environment description and an instruction into atomic pick-and-place subtasks with their
// precedence. Plain C++ (no protobuf): the gRPC adapter converts at its edge. Implementations live in
// backends/<name>/ and are chosen by name from config (backend_factory.h): "rules" (embedded default) and
// "vlm".
//
// Frames and units: scene poses are in the world (cell) frame, meters and radians (common/domain/scene.h).
// Thread-safety: every method of every implementation may be called concurrently from several threads.
//
// Status codes returned by every implementation (README.md "Error codes"):
//   INVALID_ARGUMENT     the request is bad (empty instruction, undecodable image, duplicate scene ids, an
//                        instruction the rules backend does not understand); the message names the field.
//   FAILED_PRECONDITION  the request is well-formed but no valid plan can be made for it: the scene lacks an
//                        object the instruction names (rules), or the model's answer is still invalid after
//                        the repair round (vlm), or the model server rejects our request (4xx other than
//                        429).
//   UNAVAILABLE          the model server cannot be reached or keeps failing (429/5xx/timeouts) after
//   retries. DEADLINE_EXCEEDED    the deadline passed before a valid answer. CANCELLED            the caller
//   went away (CallBounds::cancelled) before a valid answer; no further model
//                        request is sent and an exchange in flight is aborted.
//   INTERNAL             a bug: a backend built a plan that fails its own validation.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_BACKEND_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_BACKEND_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "common/image/encoded_image.h"
#include "services/subtask_generator/call_bounds.h"

namespace exs2d::subtask {

// The colour part of an observation o_t (top-down camera) is an exs2d::EncodedImage (common/image): JPEG, PNG
// or RAW_RGB8 with its width and height. It is optional everywhere: empty `data` means "no image", which the
// rules backend ignores and the vlm backend accepts (it then prompts with text only).
inline bool HasImage(const EncodedImage& image) { return !image.data.empty(); }

// A plan, or precedence added to one, and where it came from.
struct SubtaskPlan {
  // Each subtask has an id, text, pick and target references (object_id set to the scene object's id, plus its
  // category, colour and label) and predecessors; together they form a valid DAG.
  std::vector<domain::Subtask> subtasks;
  std::string backend;          // Backend that produced `subtasks`: "rules" or "vlm".
  std::string fallback_reason;  // Set when the configured backend failed and "rules" answered instead.
  std::string raw_model_text;   // The model's last reply text (vlm only), kept for debugging.
};

struct SceneCaption {
  std::string text;
  std::string backend;
  std::string fallback_reason;
  std::string raw_model_text;
};

class SubtaskBackend {
 public:
  virtual ~SubtaskBackend() = default;

  // "rules" or "vlm".
  virtual absl::string_view Name() const = 0;

  // Subtasks for `instruction` in `scene` (the environment description e_t; its object list is required:
  // every subtask names objects by their scene id) seen in `image` (optional). `bounds` (the deadline, and
  // whether the caller has gone away) bound all work, including every model call, retry and backoff.
  virtual absl::StatusOr<SubtaskPlan> GenerateSubtasks(const EncodedImage& image,
                                                       const domain::SceneDescription& scene,
                                                       absl::string_view instruction,
                                                       const CallBounds& bounds) = 0;

  // A natural-language caption of the scene (vlm: from the model; rules: from the scene's object list).
  virtual absl::StatusOr<SceneCaption> DescribeScene(const EncodedImage& image,
                                                     const domain::SceneDescription& scene,
                                                     const CallBounds& bounds) = 0;

  // The same subtasks with predecessors (re)inferred (the paper's MLLM precedence reasoner). Ids, texts, pick
  // and target are kept; every input predecessor list is replaced.
  virtual absl::StatusOr<SubtaskPlan> InferPrecedence(const std::vector<domain::Subtask>& subtasks,
                                                      const EncodedImage& image,
                                                      const domain::SceneDescription& scene,
                                                      const CallBounds& bounds) = 0;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_SUBTASK_BACKEND_H_
