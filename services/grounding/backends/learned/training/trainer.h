// Trains the learned agent's network (grounding_network.h) on demonstration samples (training_set.h), on CPU
// with libtorch: Adam, cross-entropy on the demonstrated pick cell, place cell (given the demonstrated
// pick) and turn bin (every bin the picked object's own symmetry makes equivalent counts as right: the
// turned detection mask of the object overlaps the unturned one, IoU >= 0.85 at a local maximum, so a
// square block's 0/90/180/270 degrees are one answer); Transporter-style SE(2) augmentation of the whole
// scene; mask-mode augmentation (each sample is shown with its detection masks, fixed squares or no mask, so
// one network serves all three mask modes and the "no mask" ablation measures what the masks add); a
// validation split by episode, decoded exactly as serving decodes (DecideOnStack); a checkpoint after every
// epoch that --resume continues from.
//
// Outputs in out_dir: model.pt (model_file.h: the weights of the best epoch by BetterValidation, with the
// training record and the selected epoch in its metadata), model_last.pt (the last epoch's weights, only with
// TrainerOptions::write_last), best_checkpoint.pt (the best epoch so far, kept across --resume),
// checkpoint.pt + checkpoint_optimizer.pt + checkpoint.json (resume), training.json (per-epoch figures and
// the selection), loss_curve.png.
//
// Thread-safety: not thread-safe; one training per process (libtorch's thread count is global).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINER_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/backends/learned/grounding_network.h"
#include "services/grounding/backends/learned/subtask_vocabulary.h"
#include "services/grounding/backends/learned/training/training_set.h"

namespace exs2d::grounding::learned {

struct TrainerOptions {
  std::string out_dir;
  bool resume = false;
  int epochs = 20;
  int max_iterations = 0;      // Stop after this many optimiser steps in total (0: no limit).
  double max_minutes = 0.0;    // Stop after the epoch that passes this wall time (0: no limit).
  int batch_size = 8;
  double learning_rate = 1e-3;
  uint64_t seed = 1;
  double validation_fraction = 0.1;  // Of episodes; a family keeps at least one training episode.
  double max_rotation_rad = 0.26;    // Augmentation: uniform rotation in ±this about the grid centre...
  double max_shift_px = 12.0;        // ... and shift in ±this pixels on each axis.
  double fixed_mask_probability = 0.25;
  double no_mask_probability = 0.25;
  double rotation_loss_weight = 1.0;  // Weight of the rotation cross-entropy in the summed loss.
  // Each colour, label or location token of a sample is left out with this probability (at least one token
  // stays; categories always do), so the network learns to choose from what it was told when a word is
  // unknown (the `none` mask mode with an untaught colour). Recorded in the model's metadata.
  double token_dropout = 0.0;
  // Evaluation only: load this model file, decode the validation split as serving does, write
  // evaluation.json in out_dir (per family) and return without training.
  std::string evaluate_model;
  // Start from this model file's weights (every tensor of the same name and shape; new ones, e.g. the
  // rotation guidance, keep their initialisation) instead of from scratch. Ignored on --resume.
  std::string init_model;
  // Also write the last epoch's weights as model_last.pt (model.pt holds the best epoch's).
  bool write_last = false;
  int threads = 2;
  NetworkShape shape;          // vocabulary_size is set from the vocabulary.
  nlohmann::json provenance;   // Command line, datasets, demo counts: stored in the model's metadata.
  bool quiet = false;
};

struct EpochRecord {
  int epoch = 0;
  int iterations = 0;          // Cumulative optimiser steps.
  double train_loss = 0.0;     // Mean over the epoch's batches (pick + place + rotation).
  double validation_loss = 0.0;
  double pick_accuracy = 0.0;      // Validation: decoded pick within 1 cm of the demonstrated one.
  double place_accuracy = 0.0;     // ... place within 1 cm.
  double rotation_accuracy = 0.0;  // ... turn bin within one bin (360/R degrees).
  double action_accuracy = 0.0;    // All three.
  double seconds = 0.0;            // Cumulative wall time.
  // Per family: {"samples", "pick", "place", "rotation", "all", "mask_overlap_rotation"} (validation).
  nlohmann::json per_family = nlohmann::json::object();
};

struct TrainingReport {
  std::vector<EpochRecord> epochs;
  int train_samples = 0;
  int validation_samples = 0;
  bool validation_is_training_set = false;  // Too few episodes to hold any out.
  bool stopped_early = false;
  int selected_epoch = 0;       // The epoch whose weights model.pt holds (BetterValidation over epochs >= 1).
  std::string model_path;       // model.pt
  std::string last_model_path;  // model_last.pt, or empty without TrainerOptions::write_last.
};

// The selection rule of model.pt: `candidate` is a better epoch than `incumbent` when more validation samples
// have all three right (pick and place within 1 cm, turn within one bin modulo the object's symmetry:
// EpochRecord::action_accuracy), and on a tie when its validation loss is lower. Only trained epochs (>= 1)
// compete: the as-initialised epoch 0 of --init_from is recorded, never selected.
bool BetterValidation(const EpochRecord& candidate, const EpochRecord& incumbent);

absl::StatusOr<TrainingReport> Train(std::vector<TrainingSample> samples, const SubtaskVocabulary& vocabulary,
                                     const TrainerOptions& options);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_TRAINING_TRAINER_H_
