// exs2d_train_grounding: trains the learned grounding agent from single-arm demonstration datasets
// (common/demos format, e.g. written by exs2d_record_demos) on this machine's CPUs, and writes the model
// file the grounding service's `learned` backend loads. README.md (services/grounding/backends/learned)
// has the committed runs and their figures.
//
//   exs2d_train_grounding --demos=out/demos/train100 --out=out/learned --epochs=20 --seed=1
//   exs2d_train_grounding --demos=... --out=out/learned --resume      # continue from the last checkpoint
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "services/grounding/backends/learned/model_file.h"
#include "services/grounding/backends/learned/training/trainer.h"
#include "services/grounding/backends/learned/training/training_set.h"

ABSL_FLAG(std::string, demos, "", "Comma-separated demonstration dataset folders (common/demos format).");
ABSL_FLAG(std::string, out, "",
          "Output folder: model.pt (the best validation epoch's weights), training.json, loss_curve.png, "
          "checkpoints.");
ABSL_FLAG(bool, write_last, false, "Also write the last epoch's weights as model_last.pt in --out.");
ABSL_FLAG(bool, resume, false, "Continue from the checkpoint in --out.");
ABSL_FLAG(int, epochs, 20, "Epochs (passes over the training samples).");
ABSL_FLAG(int, max_iterations, 0, "Stop after this many optimiser steps (0: no limit).");
ABSL_FLAG(double, max_minutes, 0.0, "Stop after the epoch that passes this wall time (0: no limit).");
ABSL_FLAG(int, batch_size, 8, "Samples per optimiser step.");
ABSL_FLAG(double, learning_rate, 1e-3, "Adam learning rate.");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the initialisation, the split, the shuffling and the augmentation.");
ABSL_FLAG(double, validation_fraction, 0.1, "Share of episodes held out for validation.");
ABSL_FLAG(int, threads, 2, "libtorch threads.");
ABSL_FLAG(int, rotations, 36, "Place rotations R (turn bins of 360/R degrees).");
ABSL_FLAG(int, max_episodes_per_family, 0, "Use at most this many episodes of each family (0: all).");
ABSL_FLAG(std::string, families, "", "Comma-separated families to train on (empty: all).");
ABSL_FLAG(double, augment_rotation_rad, 0.26, "SE(2) augmentation: rotation range ± (0 disables).");
ABSL_FLAG(double, augment_shift_px, 12.0, "SE(2) augmentation: shift range ± pixels.");
ABSL_FLAG(bool, rotation_guidance, false,
          "Train a rotation stream with the turn prior and the SA-Map mask overlap (grounding_network.h). "
          "The unit test's tiny run raised the loss, the 100-demonstration run lowered it (README.md).");
ABSL_FLAG(double, rotation_loss_weight, 1.0, "Weight of the rotation loss in the summed loss.");
ABSL_FLAG(double, token_dropout, 0.0, "Probability of leaving out each colour / label / location token.");
ABSL_FLAG(std::string, init_from, "",
          "Start from this model file's weights (same-named, same-shaped tensors); new tensors start fresh.");
ABSL_FLAG(std::string, guide_from, "",
          "No training: write --out/model.pt = this model file's weights in a network with rotation guidance "
          "(turn prior zero, mask weight at its initial value), its vocabulary and training record kept.");
ABSL_FLAG(std::string, evaluate, "",
          "Evaluate this model file on the validation split (evaluation.json in --out), do not train.");

namespace {

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "exs2d_train_grounding: %s\n", std::string(status.message()).c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  namespace learned = exs2d::grounding::learned;
  const std::string out = absl::GetFlag(FLAGS_out);
  if (!absl::GetFlag(FLAGS_guide_from).empty() && !out.empty()) {
    const std::string from = absl::GetFlag(FLAGS_guide_from);
    absl::StatusOr<learned::LoadedModel> start = learned::LoadModel(from);
    if (!start.ok()) return Fail(start.status());
    learned::NetworkShape shape = start->network->shape();
    shape.rotation_guidance = true;
    learned::GroundingNetwork guided(shape);
    int copied = 0;
    {
      torch::NoGradGuard no_grad;
      std::map<std::string, torch::Tensor> stored;
      for (const auto& item : start->network->named_parameters()) stored[item.key()] = item.value();
      for (auto& item : guided->named_parameters()) {
        auto it = stored.find(item.key());
        if (it != stored.end() && it->second.sizes() == item.value().sizes())
          item.value().copy_(it->second), ++copied;
      }
    }
    nlohmann::json training = start->training;
    std::vector<std::string> command(argv, argv + argc);
    training["guided_from"] = {
        {"model", from}, {"command", absl::StrJoin(command, " ")}, {"tensors_copied", copied}};
    training["rotation_guidance"] = true;
    std::filesystem::create_directories(out);
    if (absl::Status s = learned::SaveModel(out + "/model.pt", guided, start->vocabulary, training); !s.ok())
      return Fail(s);
    std::printf("wrote %s/model.pt: %s with rotation guidance, %d tensors copied\n", out.c_str(),
                from.c_str(), copied);
    return 0;
  }
  if (absl::GetFlag(FLAGS_demos).empty() || out.empty()) {
    std::fprintf(stderr, "usage: exs2d_train_grounding --demos=DIR[,DIR...] --out=DIR [--epochs=N] [--resume]\n");
    return 2;
  }
  const auto started = std::chrono::steady_clock::now();
  absl::StatusOr<std::unique_ptr<exs2d::grounding::ClassicalGrounder>> detection =
      exs2d::grounding::ClassicalGrounder::Create();
  if (!detection.ok()) return Fail(detection.status());
  learned::TrainingSetOptions set_options;
  set_options.rotations = absl::GetFlag(FLAGS_rotations);
  set_options.max_episodes_per_family = absl::GetFlag(FLAGS_max_episodes_per_family);
  for (absl::string_view f : absl::StrSplit(absl::GetFlag(FLAGS_families), ',', absl::SkipEmpty())) {
    set_options.families.emplace_back(f);
  }
  learned::TrainingSet set;
  std::vector<std::string> dirs = absl::StrSplit(absl::GetFlag(FLAGS_demos), ',', absl::SkipEmpty());
  nlohmann::json datasets = nlohmann::json::array();
  for (const std::string& dir : dirs) {
    absl::StatusOr<exs2d::demos::DemoDataset> dataset = exs2d::demos::DemoDataset::Open(dir);
    if (!dataset.ok()) return Fail(dataset.status());
    if (absl::Status s = learned::AppendTrainingSet(*dataset, **detection, set_options, set); !s.ok()) return Fail(s);
    datasets.push_back({{"dir", dir}, {"episodes", dataset->episodes().size()}, {"split", dataset->info().split},
                        {"created_by", dataset->info().created_by}});
  }
  std::printf("%zu samples from %d steps", set.samples.size(), set.steps_read);
  for (const auto& [family, n] : set.samples_per_family) std::printf("; %s %d", family.c_str(), n);
  std::printf("\n");
  for (const auto& [reason, n] : set.skipped) std::printf("skipped %d: %s\n", n, reason.c_str());
  std::vector<exs2d::domain::Subtask> subtasks;
  for (const learned::TrainingSample& s : set.samples) subtasks.push_back(s.subtask);
  const learned::SubtaskVocabulary vocabulary = learned::SubtaskVocabulary::Build(subtasks);
  if (absl::Status s = learned::AssignTokens(vocabulary, set.samples); !s.ok()) return Fail(s);
  const double preparation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("vocabulary: %d tokens; data prepared in %.1f s\n", vocabulary.size() - 1, preparation_s);

  learned::TrainerOptions options;
  options.out_dir = out;
  options.resume = absl::GetFlag(FLAGS_resume);
  options.epochs = absl::GetFlag(FLAGS_epochs);
  options.max_iterations = absl::GetFlag(FLAGS_max_iterations);
  options.max_minutes = absl::GetFlag(FLAGS_max_minutes);
  options.batch_size = absl::GetFlag(FLAGS_batch_size);
  options.learning_rate = absl::GetFlag(FLAGS_learning_rate);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.validation_fraction = absl::GetFlag(FLAGS_validation_fraction);
  options.threads = absl::GetFlag(FLAGS_threads);
  options.max_rotation_rad = absl::GetFlag(FLAGS_augment_rotation_rad);
  options.max_shift_px = absl::GetFlag(FLAGS_augment_shift_px);
  options.shape.rotations = set_options.rotations;
  options.shape.rotation_guidance = absl::GetFlag(FLAGS_rotation_guidance);
  options.rotation_loss_weight = absl::GetFlag(FLAGS_rotation_loss_weight);
  options.token_dropout = absl::GetFlag(FLAGS_token_dropout);
  options.evaluate_model = absl::GetFlag(FLAGS_evaluate);
  options.init_model = absl::GetFlag(FLAGS_init_from);
  options.write_last = absl::GetFlag(FLAGS_write_last);
  std::vector<std::string> command(argv, argv + argc);
  options.provenance = {{"command", absl::StrJoin(command, " ")},
                        {"datasets", datasets},
                        {"samples_per_family", set.samples_per_family},
                        {"skipped", set.skipped},
                        {"data_preparation_s", preparation_s}};
  absl::StatusOr<learned::TrainingReport> report = learned::Train(std::move(set.samples), vocabulary, options);
  if (!report.ok()) return Fail(report.status());
  const learned::EpochRecord& last = report->epochs.back();
  const learned::EpochRecord* selected = &last;
  for (const learned::EpochRecord& e : report->epochs) {
    if (e.epoch == report->selected_epoch) selected = &e;
  }
  for (const auto& [family, figures] : selected->per_family.items()) {
    std::printf("  %s: %s\n", family.c_str(), figures.dump().c_str());
  }
  std::printf("wrote %s: %d train / %d validation samples%s, %d epochs, %d iterations, %.1f min%s\n",
              report->model_path.c_str(), report->train_samples, report->validation_samples,
              report->validation_is_training_set ? " (validation = training set: too few episodes)" : "",
              last.epoch, last.iterations, last.seconds / 60.0,
              report->stopped_early ? " (stopped early)" : "");
  std::printf(
      "model.pt is epoch %d (best validation): pick %.3f place %.3f rotation %.3f all %.3f, loss %.4f\n",
      selected->epoch, selected->pick_accuracy, selected->place_accuracy, selected->rotation_accuracy,
      selected->action_accuracy, selected->validation_loss);
  std::printf("last epoch %d: pick %.3f place %.3f rotation %.3f all %.3f, loss %.4f%s\n", last.epoch,
              last.pick_accuracy, last.place_accuracy, last.rotation_accuracy, last.action_accuracy,
              last.validation_loss,
              report->last_model_path.empty() ? "" : (" (" + report->last_model_path + ")").c_str());
  return 0;
}
