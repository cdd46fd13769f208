// The learned agent's model file: one libtorch archive holding every parameter of GroundingNetwork under its
// dotted name and a JSON metadata string ("exs2d.metadata": format, network shape, vocabulary, how it was
// trained). The shape comes from the file, so a file always rebuilds the network it was saved from; loading
// checks every tensor against that shape.
//
// Errors (never a crash): INVALID_ARGUMENT naming the file for a missing, truncated or non-archive file, a
// missing or malformed metadata entry, an unsupported format version, a missing tensor (named), or a tensor
// whose shape differs from the network's (named, with both shapes).
//
// Thread-safety: free functions; the returned network is owned by the caller.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_MODEL_FILE_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_MODEL_FILE_H_

#include <string>

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/backends/learned/grounding_network.h"
#include "services/grounding/backends/learned/subtask_vocabulary.h"

namespace exs2d::grounding::learned {

inline constexpr int kModelFormatVersion = 1;

struct LoadedModel {
  GroundingNetwork network{nullptr};
  SubtaskVocabulary vocabulary;
  nlohmann::json training;  // Free-form: command, seed, demonstrations, wall time, validation figures.
};

// Writes atomically (a temporary file renamed over `path`). INTERNAL on a write failure.
absl::Status SaveModel(const std::string& path, GroundingNetwork& network, const SubtaskVocabulary& vocabulary,
                       const nlohmann::json& training);

absl::StatusOr<LoadedModel> LoadModel(const std::string& path);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_MODEL_FILE_H_
