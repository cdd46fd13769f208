#include "common/demos/demo_writer.h"

#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_files.h"
#include "common/demos/demo_records.h"
#include "common/status/status_macros.h"

namespace exs2d::demos {
namespace {

namespace fs = std::filesystem;
using internal::ImageFileRef;

std::string JoinPath(const std::string& a, absl::string_view b) {
  return (fs::path(a) / std::string(b)).string();
}

absl::StatusOr<ImageFileRef> WriteImage(const std::string& folder, const std::string& name,
                                        const std::string& bytes) {
  RETURN_IF_ERROR(internal::WriteFile(JoinPath(folder, name), bytes));
  ImageFileRef ref;
  ref.file = name;
  ref.bytes = static_cast<int64_t>(bytes.size());
  ref.fnv1a64 = internal::Fnv1a64Hex(bytes);
  return ref;
}

}  // namespace

absl::StatusOr<std::unique_ptr<DemoWriter>> DemoWriter::Create(const std::string& dir,
                                                               const DatasetInfo& info) {
  if (dir.empty()) return absl::InvalidArgumentError("dir: required");
  if (info.split != "train" && info.split != "eval") {
    return absl::InvalidArgumentError(
        absl::StrCat("info.split: \"", info.split, "\" is not \"train\" or \"eval\""));
  }
  for (size_t i = 0; i < info.families.size(); ++i) {
    if (info.families[i].empty())
      return absl::InvalidArgumentError(absl::StrCat("info.families[", i, "]: empty"));
  }
  std::error_code error;
  if (fs::exists(dir, error)) {
    if (!fs::is_directory(dir, error))
      return absl::AlreadyExistsError(absl::StrCat(dir, ": exists and is not a folder"));
    if (!fs::is_empty(dir, error)) {
      return absl::AlreadyExistsError(
          absl::StrCat(dir, ": folder is not empty (a dataset is never overwritten)"));
    }
  } else if (!fs::create_directories(dir, error)) {
    return absl::InternalError(absl::StrCat("cannot create ", dir, ": ", error.message()));
  }
  // An empty episodes.jsonl from the start, so that a dataset in progress has its list.
  RETURN_IF_ERROR(internal::WriteFile(JoinPath(dir, internal::kEpisodesFile), ""));
  return std::unique_ptr<DemoWriter>(new DemoWriter(dir, info));
}

absl::Status DemoWriter::BeginEpisode(const EpisodeHeader& header) {
  if (closed_) return absl::FailedPreconditionError("BeginEpisode after Close");
  if (in_episode_)
    return absl::FailedPreconditionError(absl::StrCat("episode ", header_.id, " is still open"));
  RETURN_IF_ERROR(internal::ValidateHeader(header, "header"));
  if (header.split != info_.split) {
    return absl::InvalidArgumentError(absl::StrCat("header.split: \"", header.split,
                                                   "\" differs from the dataset's \"", info_.split, "\""));
  }
  if (episode_ids_.count(header.id) > 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("header.id: \"", header.id, "\" is already in the dataset"));
  }
  const std::string folder = JoinPath(dir_, header.id);
  std::error_code error;
  if (!fs::create_directory(folder, error)) {
    return absl::InternalError(
        absl::StrCat("cannot create ", folder, ": ", error ? error.message() : std::string("it exists")));
  }
  RETURN_IF_ERROR(
      internal::WriteFile(JoinPath(folder, internal::kEpisodeFile), internal::ToJson(header).dump(2) + "\n"));
  header_ = header;
  in_episode_ = true;
  step_lines_.clear();
  last_reward_after_.reset();
  episode_ids_.insert(header.id);
  return absl::OkStatus();
}

absl::Status DemoWriter::AddStep(const DemoStep& step) {
  if (closed_) return absl::FailedPreconditionError("AddStep after Close");
  if (!in_episode_) return absl::FailedPreconditionError("AddStep outside an episode: call BeginEpisode");
  const int expected = static_cast<int>(step_lines_.size());
  if (step.index != expected) {
    return absl::InvalidArgumentError(absl::StrCat("step.index: ", step.index, ", expected ", expected));
  }
  RETURN_IF_ERROR(internal::ValidateStepValues(step, "step"));
  const observation::RgbdObservation& o = step.observation;
  if (o.intrinsics != header_.intrinsics) {
    return absl::InvalidArgumentError("step.observation.intrinsics: differ from the episode header's");
  }
  if (!o.camera_in_world.isApprox(header_.camera_in_world, 1e-12)) {
    return absl::InvalidArgumentError("step.observation.camera_in_world: differs from the episode header's");
  }
  const int width = header_.intrinsics.width_px;
  const int height = header_.intrinsics.height_px;
  if (o.color_rgb8.cols != width || o.color_rgb8.rows != height) {
    return absl::InvalidArgumentError(absl::StrCat("step.observation.color_rgb8: ", o.color_rgb8.cols, "x",
                                                   o.color_rgb8.rows, " does not match the intrinsics ",
                                                   width, "x", height));
  }
  if (o.depth_m.cols != width || o.depth_m.rows != height) {
    return absl::InvalidArgumentError(absl::StrCat("step.observation.depth_m: ", o.depth_m.cols, "x",
                                                   o.depth_m.rows, " does not match the intrinsics ", width,
                                                   "x", height));
  }
  ASSIGN_OR_RETURN(std::string color_png,
                   internal::EncodeColorPng(o.color_rgb8, "step.observation.color_rgb8"));
  ASSIGN_OR_RETURN(std::string depth_png, internal::EncodeDepthPng(o.depth_m, "step.observation.depth_m"));
  const std::string folder = JoinPath(dir_, header_.id);
  internal::StepRecord record;
  record.step = step;
  record.step.observation = observation::RgbdObservation();  // images go to files; only the time is kept
  record.step.observation.capture_time = o.capture_time;
  ASSIGN_OR_RETURN(record.color, WriteImage(folder, internal::ColorFileName(step.index), color_png));
  ASSIGN_OR_RETURN(record.depth, WriteImage(folder, internal::DepthFileName(step.index), depth_png));
  step_lines_.push_back(internal::ToJson(record).dump());
  last_reward_after_ = step.reward_after;
  return absl::OkStatus();
}

absl::Status DemoWriter::EndEpisode() {
  if (closed_) return absl::FailedPreconditionError("EndEpisode after Close");
  if (!in_episode_) return absl::FailedPreconditionError("EndEpisode outside an episode");
  if (step_lines_.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("episode ", header_.id, " has no steps"));
  }
  std::string text;
  for (const std::string& line : step_lines_) absl::StrAppend(&text, line, "\n");
  RETURN_IF_ERROR(internal::WriteFile(JoinPath(JoinPath(dir_, header_.id), internal::kStepsFile), text));
  EpisodeSummary summary;
  summary.id = header_.id;
  summary.family = header_.family;
  summary.seed = header_.seed;
  summary.split = header_.split;
  summary.instruction = header_.instruction;
  summary.steps = static_cast<int>(step_lines_.size());
  summary.final_reward = last_reward_after_;
  summaries_.push_back(summary);
  steps_written_ += summary.steps;
  // Rewritten whole (it is small): episodes.jsonl always lists exactly the finished episodes.
  std::string list;
  for (const EpisodeSummary& s : summaries_) absl::StrAppend(&list, internal::ToJson(s).dump(), "\n");
  RETURN_IF_ERROR(internal::WriteFile(JoinPath(dir_, internal::kEpisodesFile), list, /*atomic=*/true));
  bool listed = false;
  for (const std::string& family : info_.families) listed |= family == header_.family;
  if (!listed) info_.families.push_back(header_.family);
  in_episode_ = false;
  step_lines_.clear();
  return absl::OkStatus();
}

absl::Status DemoWriter::Close() {
  if (closed_) return absl::FailedPreconditionError("Close called twice");
  if (in_episode_) {
    return absl::FailedPreconditionError(
        absl::StrCat("episode ", header_.id, " is still open: call EndEpisode"));
  }
  internal::DatasetRecord record;
  record.info = info_;
  record.episodes = static_cast<int64_t>(summaries_.size());
  record.steps = steps_written_;
  RETURN_IF_ERROR(internal::WriteFile(JoinPath(dir_, internal::kDatasetFile),
                                      internal::ToJson(record).dump(2) + "\n",
                                      /*atomic=*/true));
  closed_ = true;
  return absl::OkStatus();
}

}  // namespace exs2d::demos
