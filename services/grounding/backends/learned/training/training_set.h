// Training samples for the learned agent from single-arm demonstrations (common/demos): each step becomes
// the full-resolution scene stack the network reads (network_input.h) with the detection stage's masks —
// the same classical perception masks serving uses — plus fixed-square masks for the mask-mode
// augmentation, the subtask's tokens, and the demonstrator's pick, place and turn as labels.
//
// Detection on a demonstration: the classical backend grounds the step's subtask; where its pick (or
// target) mask does not contain the demonstrated pick (or place) point — a duplicate object chosen — the
// parsed object that does contain it is used instead, and a step where none does is skipped and counted by
// reason (the demonstration and the perception disagree; training on it would teach noise).
//
// Thread-safety: BuildTrainingSet is a pure function of its inputs.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINING_SET_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINING_SET_H_

#include <map>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "common/demos/demo_dataset.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/subtask_vocabulary.h"

namespace exs2d::grounding::learned {

struct TrainingSample {
  // [8, H, W]: R, G, B, height, pick mask, target mask (detection), fixed pick square, fixed target square.
  torch::Tensor stack;
  int rows = 0;  // Unpadded grid.
  int cols = 0;
  domain::Subtask subtask;      // Completed with the detection's colour and label names.
  std::vector<int64_t> tokens;  // Filled by AssignTokens.
  float pick_row = 0, pick_col = 0;    // Full-resolution pixel coordinates (pixel centres at integers).
  float place_row = 0, place_col = 0;
  int rotation_bin = 0;                // round((place yaw - pick yaw) / (2π / R)) mod R.
  std::string family;
  std::string episode;
  int step = 0;
};

struct TrainingSet {
  std::vector<TrainingSample> samples;
  int steps_read = 0;
  std::map<std::string, int> skipped;  // Reason → count.
  std::map<std::string, int> samples_per_family;
};

struct TrainingSetOptions {
  int rotations = 36;
  double fixed_mask_size_m = 0.08;
  int max_episodes_per_family = 0;  // 0: all.
  std::vector<std::string> families;  // Empty: all.
};

// Reads every episode of `dataset` (in order) and appends its steps to `set`.
absl::Status AppendTrainingSet(const demos::DemoDataset& dataset, const ClassicalGrounder& detection,
                               const TrainingSetOptions& options, TrainingSet& set);

// Fills every sample's token ids (FAILED_PRECONDITION when a token is missing from the vocabulary).
absl::Status AssignTokens(const SubtaskVocabulary& vocabulary, std::vector<TrainingSample>& samples);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINING_SET_H_
