#include "services/grounding/backends/learned/training/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/backends/learned/model_file.h"
#include "services/grounding/backends/learned/network_input.h"

namespace exs2d::grounding::learned {
namespace {

constexpr double kPositionToleranceM = 0.01;

int HalfCell(float full_px) { return static_cast<int>(std::floor((full_px + 0.5f) / 2.0f)); }

// One sample as the network sees it in a training step: mask mode chosen, scene augmented.
struct Shown {
  torch::Tensor full;  // [6, H, W]
  float pick_row = 0, pick_col = 0, place_row = 0, place_col = 0;
  bool restricted = true;       // Masks restrict the decoded argmax (adaptive and fixed modes).
  bool detection = false;       // The masks are the detection's (adaptive mode): they guide the turn.
  std::vector<int64_t> tokens;  // After token dropout.
};

constexpr double kSymmetryIou = 0.85;

// Turn offsets s (bins) under which the object's detection mask looks like itself: s = 0 always, and every
// local maximum of IoU(mask turned by s, mask) at or above kSymmetryIou.
std::vector<int> SymmetryOffsets(const TrainingSample& sample, int crop_px, int rotations) {
  torch::NoGradGuard no_grad;
  torch::Tensor full = sample.stack.narrow(0, 0, 6).unsqueeze(0);
  torch::Tensor pick = torch::tensor({sample.pick_row, sample.pick_col}).view({1, 2});
  torch::Tensor crops = ObjectCrops(full, pick, crop_px, rotations);  // [R, 5, C, C]
  torch::Tensor masks = crops.select(1, kCropChannels - 1).reshape({rotations, -1});
  torch::Tensor reference = masks[0].unsqueeze(0);
  torch::Tensor iou =
      (masks * reference).sum(1) / (masks + reference - masks * reference).sum(1).clamp_min(1.0);
  std::vector<float> v(iou.data_ptr<float>(), iou.data_ptr<float>() + rotations);
  std::vector<int> offsets = {0};
  for (int k = 1; k < rotations; ++k) {
    const float left = v[(k + rotations - 1) % rotations], right = v[(k + 1) % rotations];
    if (v[k] >= kSymmetryIou && v[k] >= left && v[k] >= right) offsets.push_back(k);
  }
  return offsets;
}

int CircularDistance(int a, int b, int n) {
  const int d = std::abs(a - b) % n;
  return std::min(d, n - d);
}

bool TurnRight(int decoded, const TrainingSample& sample, const std::vector<int>& offsets, int rotations) {
  for (int s : offsets) {
    if (CircularDistance(decoded, (sample.rotation_bin + s) % rotations, rotations) <= 1) return true;
  }
  return false;
}

Shown Show(const TrainingSample& sample, int mode, double angle, double d_row, double d_col) {
  torch::Tensor masks;
  if (mode == 0) {
    masks = sample.stack.narrow(0, 4, 2);
  } else if (mode == 1) {
    masks = sample.stack.narrow(0, 6, 2);
  } else {
    masks = torch::zeros({2, sample.stack.size(1), sample.stack.size(2)});
    masks.narrow(1, 0, sample.rows).narrow(2, 0, sample.cols).fill_(1.0);
  }
  torch::Tensor full = torch::cat({sample.stack.narrow(0, 0, 4), masks}, 0).unsqueeze(0);
  torch::Tensor pick = torch::tensor({sample.pick_row, sample.pick_col}).view({1, 2});
  torch::Tensor place = torch::tensor({sample.place_row, sample.place_col}).view({1, 2});
  if (angle != 0.0 || d_row != 0.0 || d_col != 0.0) full = TransformStack(full, angle, d_row, d_col, {&pick, &place});
  Shown shown;
  shown.full = full[0];
  shown.pick_row = pick[0][0].item<float>();
  shown.pick_col = pick[0][1].item<float>();
  shown.place_row = place[0][0].item<float>();
  shown.place_col = place[0][1].item<float>();
  shown.restricted = mode != 2;
  shown.detection = mode == 0;
  shown.tokens = sample.tokens;
  return shown;
}

bool InGrid(const TrainingSample& s, float row, float col) {
  return row >= 0 && col >= 0 && row <= s.rows - 1 && col <= s.cols - 1;
}

// The loss of a batch of shown samples (mean over the batch of pick + place + rotation cross-entropy).
torch::Tensor BatchLoss(GroundingNetwork& network, const std::vector<Shown>& shown,
                        const std::vector<const TrainingSample*>& samples,
                        const std::vector<const std::vector<int>*>& symmetry, double rotation_weight) {
  const NetworkShape& shape = network->shape();
  const int64_t batch = static_cast<int64_t>(shown.size());
  std::vector<torch::Tensor> fulls;
  std::vector<int64_t> token_ids;
  std::vector<float> pick_half, pick_full, place_full;
  std::vector<int64_t> pick_index, place_index;
  const int rotations = shape.rotations;
  torch::Tensor turn_right = torch::zeros({batch, rotations}, torch::kBool);  // Equivalent turn bins.
  std::vector<float> guidance;
  for (int64_t b = 0; b < batch; ++b) {
    fulls.push_back(shown[b].full);
    token_ids.insert(token_ids.end(), shown[b].tokens.begin(), shown[b].tokens.end());
  }
  torch::Tensor full = torch::stack(fulls);
  const int64_t half_rows = full.size(2) / 2, half_cols = full.size(3) / 2;
  for (int64_t b = 0; b < batch; ++b) {
    const int pr = std::clamp(HalfCell(shown[b].pick_row), 0, static_cast<int>(half_rows) - 1);
    const int pc = std::clamp(HalfCell(shown[b].pick_col), 0, static_cast<int>(half_cols) - 1);
    const int qr = std::clamp(HalfCell(shown[b].place_row), 0, static_cast<int>(half_rows) - 1);
    const int qc = std::clamp(HalfCell(shown[b].place_col), 0, static_cast<int>(half_cols) - 1);
    pick_half.insert(pick_half.end(), {static_cast<float>(pr), static_cast<float>(pc)});
    pick_full.insert(pick_full.end(), {shown[b].pick_row, shown[b].pick_col});
    place_full.insert(place_full.end(), {shown[b].place_row, shown[b].place_col});
    pick_index.push_back(pr * half_cols + pc);
    place_index.push_back(qr * half_cols + qc);
    for (int offset : *symmetry[b]) turn_right[b][(samples[b]->rotation_bin + offset) % rotations] = true;
    guidance.push_back(shown[b].detection ? 1.0f : 0.0f);
  }
  torch::Tensor tokens = torch::tensor(token_ids, torch::kLong).view({batch, -1});
  torch::Tensor embedding = network->Embed(tokens);
  torch::Tensor pick_target = torch::tensor(pick_index, torch::kLong);
  torch::Tensor place_target = torch::tensor(place_index, torch::kLong);

  // Restricted softmax where the masks restrict decoding (the demonstrated cell always allowed).
  torch::Tensor half_masks = torch::avg_pool2d(full.narrow(1, 4, 2), 2) > 0;  // [B, 2, h, w]
  auto restricted_logits = [&](torch::Tensor logits, int channel, const torch::Tensor& target) {
    torch::Tensor flat = logits.reshape({batch, -1});
    torch::Tensor allowed = half_masks.select(1, channel).reshape({batch, -1}).clone();
    allowed.scatter_(1, target.view({-1, 1}), true);
    for (int64_t b = 0; b < batch; ++b) {
      if (!shown[b].restricted) allowed[b].fill_(true);
    }
    return flat.masked_fill(allowed.logical_not(), -1e9);
  };
  torch::Tensor pick_logits = network->pick->forward(PickInput(full), embedding);
  torch::Tensor place_logits =
      network->place->forward(PlaceInput(full, torch::tensor(pick_half).view({batch, 2})), embedding);
  torch::Tensor rotation_logits = network->rotation->forward(
      ObjectCrops(full, torch::tensor(pick_full).view({batch, 2}), shape.crop_px, shape.rotations),
      TargetCrops(full, torch::tensor(place_full).view({batch, 2}), shape.crop_px), embedding,
      shape.rotations, torch::tensor(guidance));
  // -log P(any equivalent turn): the object's symmetry makes those bins one answer.
  torch::Tensor rotation_loss =
      (torch::logsumexp(rotation_logits, 1) -
       torch::logsumexp(rotation_logits.masked_fill(turn_right.logical_not(), -1e9), 1))
          .mean();
  return torch::nn::functional::cross_entropy(restricted_logits(pick_logits, 0, pick_target), pick_target) +
         torch::nn::functional::cross_entropy(restricted_logits(place_logits, 1, place_target),
                                              place_target) +
         rotation_weight * rotation_loss;
}

void Evaluate(GroundingNetwork& network, const std::vector<const TrainingSample*>& validation,
              const std::map<const TrainingSample*, std::vector<int>>& symmetry, double pixel_m,
              double rotation_weight, EpochRecord& record) {
  if (validation.empty()) return;
  network->eval();
  int pick_ok = 0, place_ok = 0, rotation_ok = 0, all_ok = 0;
  double loss = 0.0;
  const NetworkShape& shape = network->shape();
  const int rotations = shape.rotations;
  struct Counts {
    int samples = 0, pick = 0, place = 0, rotation = 0, all = 0, overlap = 0;
  };
  std::map<std::string, Counts> families;
  for (const TrainingSample* sample : validation) {
    const Shown shown = Show(*sample, /*mode=*/0, 0.0, 0.0, 0.0);
    const std::vector<int>& offsets = symmetry.at(sample);
    Counts& family = families[sample->family];
    ++family.samples;
    {
      torch::NoGradGuard no_grad;
      loss += BatchLoss(network, {shown}, {sample}, {&offsets}, rotation_weight).item<double>();
      // The masks alone: the turn whose object mask overlaps the target mask best, at the demonstrated
      // pick and place (the diagnosis of what the SA-Map masks can tell the rotation stream).
      torch::Tensor full = shown.full.unsqueeze(0);
      torch::Tensor overlap = CropMaskOverlap(
          ObjectCrops(full, torch::tensor({shown.pick_row, shown.pick_col}).view({1, 2}), shape.crop_px,
                      rotations),
          TargetCrops(full, torch::tensor({shown.place_row, shown.place_col}).view({1, 2}), shape.crop_px),
          rotations);
      family.overlap +=
          TurnRight(static_cast<int>(overlap[0].argmax().item<int64_t>()), *sample, offsets, rotations);
    }
    absl::StatusOr<LearnedDecision> decision = DecideOnStack(network, shown.full, sample->rows, sample->cols,
                                                             sample->tokens, /*restrict_to_masks=*/true,
                                                             /*detection_masks=*/true);
    if (!decision.ok()) continue;
    const double pick_error = std::hypot(decision->pick_px.y - sample->pick_row, decision->pick_px.x - sample->pick_col) * pixel_m;
    const double place_error =
        std::hypot(decision->place_px.y - sample->place_row, decision->place_px.x - sample->place_col) *
        pixel_m;
    const bool pick_good = pick_error <= kPositionToleranceM;
    const bool place_good = place_error <= kPositionToleranceM;
    const bool rotation_good = TurnRight(decision->rotation_bin, *sample, offsets, rotations);
    pick_ok += pick_good;
    place_ok += place_good;
    rotation_ok += rotation_good;
    all_ok += pick_good && place_good && rotation_good;
    family.pick += pick_good;
    family.place += place_good;
    family.rotation += rotation_good;
    family.all += pick_good && place_good && rotation_good;
  }
  record.per_family = nlohmann::json::object();
  for (const auto& [name, c] : families) {
    const double m = std::max(1, c.samples);
    record.per_family[name] = {{"samples", c.samples}, {"pick", c.pick / m},
                               {"place", c.place / m}, {"rotation", c.rotation / m},
                               {"all", c.all / m},     {"mask_overlap_rotation", c.overlap / m}};
  }
  const double n = static_cast<double>(validation.size());
  record.validation_loss = loss / n;
  record.pick_accuracy = pick_ok / n;
  record.place_accuracy = place_ok / n;
  record.rotation_accuracy = rotation_ok / n;
  record.action_accuracy = all_ok / n;
  network->train();
}

nlohmann::json EpochJson(const EpochRecord& r) {
  return {{"epoch", r.epoch},
          {"iterations", r.iterations},
          {"train_loss", r.train_loss},
          {"validation_loss", r.validation_loss},
          {"pick_accuracy", r.pick_accuracy},
          {"place_accuracy", r.place_accuracy},
          {"rotation_accuracy", r.rotation_accuracy},
          {"action_accuracy", r.action_accuracy},
          {"seconds", r.seconds},
          {"per_family", r.per_family}};
}

EpochRecord EpochFromJson(const nlohmann::json& j) {
  EpochRecord r;
  r.epoch = j.value("epoch", 0);
  r.iterations = j.value("iterations", 0);
  r.train_loss = j.value("train_loss", 0.0);
  r.validation_loss = j.value("validation_loss", 0.0);
  r.pick_accuracy = j.value("pick_accuracy", 0.0);
  r.place_accuracy = j.value("place_accuracy", 0.0);
  r.rotation_accuracy = j.value("rotation_accuracy", 0.0);
  r.action_accuracy = j.value("action_accuracy", 0.0);
  r.seconds = j.value("seconds", 0.0);
  r.per_family = j.value("per_family", nlohmann::json::object());
  return r;
}

// Loss curve (train and validation, log scale) above the validation accuracies; a grey line at the epoch
// model.pt holds.
absl::Status DrawLossCurve(const std::vector<EpochRecord>& epochs, int selected_epoch,
                           const std::string& path) {
  const int width = 900, height = 560, left = 70, right = 20, top = 30, plot_h = 220, gap = 60;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (epochs.empty()) return absl::OkStatus();
  double lo = 1e9, hi = -1e9;
  for (const EpochRecord& e : epochs) {
    for (double v : {e.train_loss, e.validation_loss}) {
      if (v > 0) lo = std::min(lo, std::log10(v)), hi = std::max(hi, std::log10(v));
    }
  }
  if (hi <= lo) hi = lo + 1;
  const int last = epochs.back().epoch, first = epochs.front().epoch;
  auto x_of = [&](int epoch) { return left + (width - left - right) * (last == first ? 1.0 : double(epoch - first) / (last - first)); };
  auto draw_axes = [&](int y0, const std::string& title) {
    cv::rectangle(image, cv::Point(left, y0), cv::Point(width - right, y0 + plot_h), cv::Scalar(0, 0, 0), 1);
    cv::putText(image, title, cv::Point(left, y0 - 8), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  auto polyline = [&](int y0, auto value, double vmin, double vmax, cv::Scalar color) {
    std::vector<cv::Point> points;
    for (const EpochRecord& e : epochs) {
      const double v = value(e);
      if (!std::isfinite(v)) continue;
      const double t = (v - vmin) / (vmax - vmin);
      points.emplace_back(static_cast<int>(x_of(e.epoch)), static_cast<int>(y0 + plot_h * (1.0 - std::clamp(t, 0.0, 1.0))));
    }
    if (points.size() > 1) cv::polylines(image, points, false, color, 2, cv::LINE_AA);
    for (const cv::Point& p : points) cv::circle(image, p, 2, color, -1);
  };
  draw_axes(top, absl::StrFormat("loss (log10 %.2f .. %.2f): train = blue, validation = red", lo, hi));
  polyline(top, [](const EpochRecord& e) { return e.train_loss > 0 ? std::log10(e.train_loss) : NAN; }, lo, hi, cv::Scalar(200, 80, 0));
  polyline(top, [](const EpochRecord& e) { return e.validation_loss > 0 ? std::log10(e.validation_loss) : NAN; }, lo, hi, cv::Scalar(0, 0, 220));
  const int y2 = top + plot_h + gap;
  draw_axes(y2, "validation accuracy 0..1: pick = blue, place = green, rotation = orange, all three = black");
  polyline(y2, [](const EpochRecord& e) { return e.pick_accuracy; }, 0.0, 1.0, cv::Scalar(200, 80, 0));
  polyline(y2, [](const EpochRecord& e) { return e.place_accuracy; }, 0.0, 1.0, cv::Scalar(0, 160, 0));
  polyline(y2, [](const EpochRecord& e) { return e.rotation_accuracy; }, 0.0, 1.0, cv::Scalar(0, 140, 255));
  polyline(y2, [](const EpochRecord& e) { return e.action_accuracy; }, 0.0, 1.0, cv::Scalar(0, 0, 0));
  const int selected_x = static_cast<int>(x_of(selected_epoch));
  for (int y0 : {top, y2}) {
    cv::line(image, cv::Point(selected_x, y0), cv::Point(selected_x, y0 + plot_h), cv::Scalar(160, 160, 160),
             1);
  }
  cv::putText(image, absl::StrFormat("epochs %d..%d; grey: model.pt = epoch %d", first, last, selected_epoch),
              cv::Point(left, height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) return absl::InternalError("loss curve: PNG encoding failed");
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

absl::Status WriteJson(const std::string& path, const nlohmann::json& json) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << json.dump(2) << "\n";
    if (!out) return absl::InternalError(absl::StrCat("cannot write ", temporary));
  }
  std::error_code code;
  std::filesystem::rename(temporary, path, code);
  if (code) return absl::InternalError(absl::StrCat("cannot rename ", temporary, ": ", code.message()));
  return absl::OkStatus();
}

}  // namespace

bool BetterValidation(const EpochRecord& candidate, const EpochRecord& incumbent) {
  if (candidate.action_accuracy != incumbent.action_accuracy) {
    return candidate.action_accuracy > incumbent.action_accuracy;
  }
  return candidate.validation_loss < incumbent.validation_loss;
}

absl::StatusOr<TrainingReport> Train(std::vector<TrainingSample> samples, const SubtaskVocabulary& vocabulary,
                                     const TrainerOptions& options) {
  if (samples.empty()) return absl::InvalidArgumentError("training: no samples");
  if (options.out_dir.empty()) return absl::InvalidArgumentError("training: out_dir is empty");
  if (options.batch_size < 1 || options.epochs < 1) return absl::InvalidArgumentError("training: batch_size and epochs must be >= 1");
  for (const TrainingSample& s : samples) {
    if (s.stack.sizes() != samples.front().stack.sizes()) {
      return absl::InvalidArgumentError(absl::StrCat("training: episode ", s.episode,
                                                     " has another workspace grid than the first; train one cell's demonstrations together"));
    }
    if (s.tokens.empty()) return absl::FailedPreconditionError("training: samples have no tokens (AssignTokens)");
  }
  std::filesystem::create_directories(options.out_dir);
  torch::set_num_threads(options.threads);
  torch::manual_seed(options.seed);
  std::mt19937_64 rng(options.seed);

  // Validation split by episode: hash order, at most validation_fraction of the episodes, and never a
  // family's last training episode.
  std::map<std::string, std::string> family_of;
  for (const TrainingSample& s : samples) family_of[s.episode] = s.family;
  std::vector<std::string> episodes;
  for (const auto& [episode, family] : family_of) episodes.push_back(episode);
  std::shuffle(episodes.begin(), episodes.end(), std::mt19937_64(options.seed ^ 0x9e3779b97f4a7c15ULL));
  std::map<std::string, int> train_episodes_left;
  for (const auto& [episode, family] : family_of) ++train_episodes_left[family];
  std::set<std::string> validation_episodes;
  const int wanted = static_cast<int>(std::floor(options.validation_fraction * episodes.size()));
  for (const std::string& episode : episodes) {
    if (static_cast<int>(validation_episodes.size()) >= wanted) break;
    if (train_episodes_left[family_of[episode]] <= 1) continue;
    --train_episodes_left[family_of[episode]];
    validation_episodes.insert(episode);
  }
  std::vector<const TrainingSample*> train, validation;
  for (const TrainingSample& s : samples) (validation_episodes.count(s.episode) ? validation : train).push_back(&s);
  TrainingReport report;
  report.train_samples = static_cast<int>(train.size());
  report.validation_samples = static_cast<int>(validation.size());
  if (validation.empty()) {
    validation = train;
    report.validation_is_training_set = true;
  }

  NetworkShape shape = options.shape;
  shape.vocabulary_size = vocabulary.size();
  GroundingNetwork network(shape);
  if (!options.evaluate_model.empty()) {
    ASSIGN_OR_RETURN(LoadedModel loaded, LoadModel(options.evaluate_model));
    if (loaded.vocabulary.tokens() != vocabulary.tokens()) {
      return absl::FailedPreconditionError(
          absl::StrCat("evaluate: ", options.evaluate_model, " was trained with another vocabulary"));
    }
    network = loaded.network;
    shape = network->shape();
  }
  nlohmann::json initialised_from;
  if (!options.init_model.empty() &&
      !(options.resume && std::filesystem::exists(options.out_dir + "/checkpoint.json"))) {
    ASSIGN_OR_RETURN(LoadedModel start, LoadModel(options.init_model));
    if (start.vocabulary.tokens() != vocabulary.tokens()) {
      return absl::FailedPreconditionError(
          absl::StrCat("init: ", options.init_model, " was trained with another vocabulary"));
    }
    torch::NoGradGuard no_grad;
    std::map<std::string, torch::Tensor> stored;
    for (const auto& item : start.network->named_parameters()) stored[item.key()] = item.value();
    int copied = 0, kept = 0;
    for (auto& item : network->named_parameters()) {
      auto it = stored.find(item.key());
      if (it != stored.end() && it->second.sizes() == item.value().sizes()) {
        item.value().copy_(it->second);
        ++copied;
      } else {
        ++kept;
      }
    }
    initialised_from = {{"model", options.init_model},
                        {"tensors_copied", copied},
                        {"tensors_new", kept},
                        {"its_training", start.training}};
    if (!options.quiet)
      std::printf("initialised from %s: %d tensors copied, %d new\n", options.init_model.c_str(), copied,
                  kept);
  }
  // The turn bins each sample's object symmetry makes equivalent (from its detection mask).
  std::map<const TrainingSample*, std::vector<int>> symmetry;
  for (const TrainingSample& s : samples) symmetry[&s] = SymmetryOffsets(s, shape.crop_px, shape.rotations);
  if (!options.evaluate_model.empty()) {
    EpochRecord record;
    Evaluate(network, validation, symmetry, kRavensPixelSizeM, options.rotation_loss_weight, record);
    nlohmann::json evaluation = EpochJson(record);
    evaluation["model"] = options.evaluate_model;
    evaluation["validation_samples"] = report.validation_samples;
    RETURN_IF_ERROR(WriteJson(options.out_dir + "/evaluation.json", evaluation));
    report.epochs.push_back(record);
    report.model_path = options.evaluate_model;
    return report;
  }
  // Attribute tokens (colour, label, location) may be dropped; categories never.
  std::vector<bool> is_attribute(vocabulary.size(), false);
  for (int id = 1; id < vocabulary.size(); ++id) {
    is_attribute[id] = !absl::StrContains(vocabulary.tokens()[id - 1], ".category=");
  }
  const std::string checkpoint_model = options.out_dir + "/checkpoint.pt";
  const std::string checkpoint_optimizer = options.out_dir + "/checkpoint_optimizer.pt";
  const std::string checkpoint_state = options.out_dir + "/checkpoint.json";
  const std::string best_checkpoint = options.out_dir + "/best_checkpoint.pt";
  int start_epoch = 1, iterations = 0;
  int best_epoch = 0;  // 0: no trained epoch yet.
  double seconds_before = 0.0;
  const bool resuming = options.resume && std::filesystem::exists(checkpoint_state);
  if (resuming) {
    ASSIGN_OR_RETURN(LoadedModel loaded, LoadModel(checkpoint_model));
    if (loaded.vocabulary.tokens() != vocabulary.tokens()) {
      return absl::FailedPreconditionError(absl::StrCat("resume: ", checkpoint_model,
                                                        " was trained with another vocabulary (other demonstrations?)"));
    }
    network = loaded.network;
  }
  torch::optim::Adam optimizer(network->parameters(), torch::optim::AdamOptions(options.learning_rate));
  if (resuming) {
    try {
      torch::load(optimizer, checkpoint_optimizer);
    } catch (const c10::Error& error) {
      return absl::InvalidArgumentError(absl::StrCat("resume: ", checkpoint_optimizer, " unreadable: ",
                                                     std::string(error.what()).substr(0, 200)));
    }
    std::ifstream in(checkpoint_state);
    nlohmann::json state = nlohmann::json::parse(in, nullptr, false);
    if (state.is_discarded()) return absl::InvalidArgumentError(absl::StrCat("resume: ", checkpoint_state, " is not JSON"));
    for (const nlohmann::json& e : state.value("epochs", nlohmann::json::array())) report.epochs.push_back(EpochFromJson(e));
    start_epoch = state.value("epoch", 0) + 1;
    iterations = state.value("iterations", 0);
    best_epoch = state.value("best_epoch", 0);
    if (best_epoch > 0 && !std::filesystem::exists(best_checkpoint)) {
      return absl::FailedPreconditionError(absl::StrCat("resume: ", checkpoint_state, " names best epoch ",
                                                        best_epoch, " but ", best_checkpoint, " is missing"));
    }
    seconds_before = report.epochs.empty() ? 0.0 : report.epochs.back().seconds;
    rng.seed(options.seed + static_cast<uint64_t>(start_epoch));
    if (!options.quiet) std::printf("resuming after epoch %d (%d iterations)\n", start_epoch - 1, iterations);
  }
  const double pixel_m = kRavensPixelSizeM;
  if (!initialised_from.is_null() && !resuming) {
    // Epoch 0: the started-from weights with the new parts as initialised, decoded as served.
    EpochRecord record;
    Evaluate(network, validation, symmetry, pixel_m, options.rotation_loss_weight, record);
    report.epochs.push_back(record);
    if (!options.quiet) {
      std::printf("epoch 0 (as initialised): validation pick %.2f place %.2f rotation %.2f all %.2f\n",
                  record.pick_accuracy, record.place_accuracy, record.rotation_accuracy,
                  record.action_accuracy);
      for (const auto& [family, figures] : record.per_family.items())
        std::printf("  %s: %s\n", family.c_str(), figures.dump().c_str());
      std::fflush(stdout);
    }
  }
  network->train();
  const auto started = std::chrono::steady_clock::now();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int epoch = start_epoch; epoch <= options.epochs; ++epoch) {
    std::vector<const TrainingSample*> order = train;
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0.0;
    int batches = 0;
    for (size_t begin = 0; begin < order.size(); begin += options.batch_size) {
      if (options.max_iterations > 0 && iterations >= options.max_iterations) break;
      // On a shared machine an epoch can outlast the budget: stop inside it (the epoch is then partial).
      if (options.max_minutes > 0 &&
          seconds_before +
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >=
              60.0 * options.max_minutes) {
        break;
      }
      std::vector<Shown> shown;
      std::vector<const TrainingSample*> batch;
      std::vector<const std::vector<int>*> batch_symmetry;
      for (size_t i = begin; i < std::min(order.size(), begin + options.batch_size); ++i) {
        const TrainingSample& s = *order[i];
        const double u = unit(rng);
        const int mode = u < options.no_mask_probability ? 2 : (u < options.no_mask_probability + options.fixed_mask_probability ? 1 : 0);
        Shown candidate = Show(s, mode, 0.0, 0.0, 0.0);
        for (int attempt = 0; attempt < 3; ++attempt) {
          const double angle = (2.0 * unit(rng) - 1.0) * options.max_rotation_rad;
          const double dr = (2.0 * unit(rng) - 1.0) * options.max_shift_px;
          const double dc = (2.0 * unit(rng) - 1.0) * options.max_shift_px;
          Shown augmented = Show(s, mode, angle, dr, dc);
          if (InGrid(s, augmented.pick_row, augmented.pick_col) && InGrid(s, augmented.place_row, augmented.place_col)) {
            candidate = std::move(augmented);
            break;
          }
        }
        if (options.token_dropout > 0.0) {
          std::vector<int64_t> kept;
          for (int64_t id : candidate.tokens) {
            if (id != 0 && !(is_attribute[id] && unit(rng) < options.token_dropout)) kept.push_back(id);
          }
          if (!kept.empty()) {
            kept.resize(candidate.tokens.size(), 0);
            candidate.tokens = std::move(kept);
          }
        }
        shown.push_back(std::move(candidate));
        batch.push_back(&s);
        batch_symmetry.push_back(&symmetry.at(&s));
      }
      optimizer.zero_grad();
      torch::Tensor loss = BatchLoss(network, shown, batch, batch_symmetry, options.rotation_loss_weight);
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      ++batches;
      ++iterations;
    }
    EpochRecord record;
    record.epoch = epoch;
    record.iterations = iterations;
    record.train_loss = batches > 0 ? loss_sum / batches : 0.0;
    Evaluate(network, validation, symmetry, pixel_m, options.rotation_loss_weight, record);
    record.seconds = seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    report.epochs.push_back(record);
    if (!options.quiet) {
      std::printf("epoch %d: %d iterations, train loss %.4f, validation loss %.4f, pick %.2f place %.2f rotation %.2f all %.2f, %.0f s\n",
                  epoch, iterations, record.train_loss, record.validation_loss, record.pick_accuracy,
                  record.place_accuracy, record.rotation_accuracy, record.action_accuracy, record.seconds);
      std::fflush(stdout);
    }
    nlohmann::json epochs_json = nlohmann::json::array();
    for (const EpochRecord& e : report.epochs) epochs_json.push_back(EpochJson(e));
    const EpochRecord* incumbent = nullptr;
    for (const EpochRecord& e : report.epochs) {
      if (e.epoch == best_epoch && best_epoch > 0) incumbent = &e;
    }
    if (incumbent == nullptr || BetterValidation(record, *incumbent)) {
      RETURN_IF_ERROR(SaveModel(best_checkpoint, network, vocabulary, options.provenance));
      best_epoch = epoch;
    }
    RETURN_IF_ERROR(SaveModel(checkpoint_model, network, vocabulary, options.provenance));
    try {
      torch::save(optimizer, checkpoint_optimizer);
    } catch (const c10::Error& error) {
      return absl::InternalError(absl::StrCat("cannot write ", checkpoint_optimizer));
    }
    RETURN_IF_ERROR(WriteJson(
        checkpoint_state,
        {{"epoch", epoch}, {"iterations", iterations}, {"best_epoch", best_epoch}, {"epochs", epochs_json}}));
    const bool out_of_iterations = options.max_iterations > 0 && iterations >= options.max_iterations;
    const bool out_of_time = options.max_minutes > 0 && record.seconds >= 60.0 * options.max_minutes;
    if ((out_of_iterations || out_of_time) && epoch < options.epochs) {
      report.stopped_early = true;
      break;
    }
  }
  if (best_epoch == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("training: no epoch was trained in ", options.out_dir, " (already at --epochs?)"));
  }
  nlohmann::json epochs_json = nlohmann::json::array();
  for (const EpochRecord& e : report.epochs) epochs_json.push_back(EpochJson(e));
  const EpochRecord& last = report.epochs.back();
  const EpochRecord* best = &last;
  for (const EpochRecord& e : report.epochs) {
    if (e.epoch == best_epoch) best = &e;
  }
  nlohmann::json training = options.provenance;
  training["seed"] = options.seed;
  training["epochs"] = last.epoch;
  training["iterations"] = last.iterations;
  training["batch_size"] = options.batch_size;
  training["learning_rate"] = options.learning_rate;
  training["rotation_loss_weight"] = options.rotation_loss_weight;
  training["token_dropout"] = options.token_dropout;
  training["rotation_guidance"] = shape.rotation_guidance;
  if (!initialised_from.is_null()) training["initialised_from"] = initialised_from;
  training["train_samples"] = report.train_samples;
  training["validation_samples"] = report.validation_samples;
  training["validation_is_training_set"] = report.validation_is_training_set;
  training["wall_time_s"] = last.seconds;
  training["final_validation"] = EpochJson(last);
  training["stopped_early"] = report.stopped_early;
  training["selection"] = {
      {"rule",
       "the trained epoch (>= 1) with the highest validation action_accuracy (pick and place within 1 cm and "
       "turn within one bin, all three), ties by the lower validation_loss"},
      {"selected_epoch", best->epoch},
      {"selected_iterations", best->iterations},
      {"last_epoch", last.epoch}};
  nlohmann::json best_training = training;
  best_training["validation"] = EpochJson(*best);
  {
    ASSIGN_OR_RETURN(LoadedModel selected, LoadModel(best_checkpoint));
    report.model_path = options.out_dir + "/model.pt";
    RETURN_IF_ERROR(SaveModel(report.model_path, selected.network, vocabulary, best_training));
  }
  report.selected_epoch = best->epoch;
  if (options.write_last) {
    nlohmann::json last_training = training;
    last_training["validation"] = EpochJson(last);
    last_training["selection"]["model_last"] = "this file: the last epoch's weights";
    report.last_model_path = options.out_dir + "/model_last.pt";
    RETURN_IF_ERROR(SaveModel(report.last_model_path, network, vocabulary, last_training));
  }
  nlohmann::json summary = best_training;
  summary["per_epoch"] = epochs_json;
  RETURN_IF_ERROR(WriteJson(options.out_dir + "/training.json", summary));
  RETURN_IF_ERROR(DrawLossCurve(report.epochs, best->epoch, options.out_dir + "/loss_curve.png"));
  return report;
}

}  // namespace exs2d::grounding::learned
