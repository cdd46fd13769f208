#include "common/demos/demo_dataset.h"

#include <filesystem>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/demos/demo_files.h"
#include "common/demos/demo_records.h"
#include "common/status/status_macros.h"

namespace exs2d::demos {
namespace {

namespace fs = std::filesystem;

std::string JoinPath(const std::string& a, absl::string_view b) {
  return (fs::path(a) / std::string(b)).string();
}

// Non-empty lines of a JSON-lines file, each with its 1-based line number. A file must end with a newline:
// a last line without one is what a writer cut off mid-line leaves.
absl::StatusOr<std::vector<std::pair<int, std::string>>> JsonLines(const std::string& text,
                                                                   absl::string_view name) {
  std::vector<std::pair<int, std::string>> lines;
  if (!text.empty() && text.back() != '\n') {
    return absl::InvalidArgumentError(absl::StrCat(name, ": last line is not terminated (truncated file?)"));
  }
  int number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++number;
    if (line.empty()) continue;
    lines.emplace_back(number, std::string(line));
  }
  return lines;
}

absl::Status Mismatch(absl::string_view where, absl::string_view key, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", key, ": ", what));
}

// Loads one image file of a step and checks its size and checksum against the steps.jsonl record.
absl::StatusOr<std::string> LoadChecked(const std::string& folder, const std::string& episode_id,
                                        const internal::ImageFileRef& ref, absl::string_view where,
                                        absl::string_view key) {
  const std::string name = absl::StrCat(episode_id, "/", ref.file);
  ASSIGN_OR_RETURN(std::string bytes, internal::ReadFile(JoinPath(folder, ref.file), name));
  if (static_cast<int64_t>(bytes.size()) != ref.bytes) {
    return absl::DataLossError(absl::StrCat(name, ": ", bytes.size(), " bytes, but ", where, " ", key,
                                            ".bytes says ", ref.bytes, " (truncated or replaced?)"));
  }
  const std::string checksum = internal::Fnv1a64Hex(bytes);
  if (checksum != ref.fnv1a64) {
    return absl::DataLossError(absl::StrCat(name, ": FNV-1a 64 is ", checksum, ", but ", where, " ", key,
                                            ".fnv1a64 says ", ref.fnv1a64, " (corrupted?)"));
  }
  return bytes;
}

}  // namespace

absl::StatusOr<DemoDataset> DemoDataset::Open(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) return absl::NotFoundError(absl::StrCat(dir, ": no such folder"));
  DemoDataset dataset;
  dataset.dir_ = dir;
  const std::string dataset_name(internal::kDatasetFile);
  absl::StatusOr<std::string> dataset_text = internal::ReadFile(JoinPath(dir, dataset_name), dataset_name);
  if (absl::IsNotFound(dataset_text.status())) {
    return absl::NotFoundError(
        absl::StrCat(dataset_name, ": missing file (a dataset is valid only once its ", "writer closed it)"));
  }
  if (!dataset_text.ok()) return dataset_text.status();
  ASSIGN_OR_RETURN(nlohmann::json dataset_json, internal::ParseJsonText(*dataset_text, dataset_name));
  ASSIGN_OR_RETURN(internal::DatasetRecord record, internal::ParseDataset(dataset_json, dataset_name));
  dataset.info_ = record.info;

  const std::string list_name(internal::kEpisodesFile);
  ASSIGN_OR_RETURN(std::string list_text, internal::ReadFile(JoinPath(dir, list_name), list_name));
  ASSIGN_OR_RETURN(auto lines, JsonLines(list_text, list_name));
  std::set<std::string> ids;
  int64_t steps = 0;
  for (const auto& [number, line] : lines) {
    const std::string where = absl::StrCat(list_name, " line ", number);
    ASSIGN_OR_RETURN(nlohmann::json json, internal::ParseJsonText(line, where));
    ASSIGN_OR_RETURN(EpisodeSummary summary, internal::ParseEpisodeSummary(json, where));
    if (!ids.insert(summary.id).second)
      return Mismatch(where, "id", absl::StrCat("\"", summary.id, "\" repeats"));
    if (summary.split != dataset.info_.split) {
      return Mismatch(
          where, "split",
          absl::StrCat("\"", summary.split, "\" differs from dataset.json's \"", dataset.info_.split, "\""));
    }
    steps += summary.steps;
    dataset.episodes_.push_back(std::move(summary));
  }
  if (record.episodes != static_cast<int64_t>(dataset.episodes_.size())) {
    return Mismatch(dataset_name, "episodes",
                    absl::StrCat(record.episodes, ", but ", list_name, " lists ", dataset.episodes_.size()));
  }
  if (record.steps != steps) {
    return Mismatch(dataset_name, "steps",
                    absl::StrCat(record.steps, ", but ", list_name, "'s steps add up to ", steps));
  }
  dataset.total_steps_ = steps;
  return dataset;
}

absl::StatusOr<DemoEpisode> DemoDataset::ReadEpisode(size_t index) const {
  if (index >= episodes_.size()) {
    return absl::OutOfRangeError(absl::StrCat("episode ", index, ": the dataset has ", episodes_.size()));
  }
  const EpisodeSummary& summary = episodes_[index];
  const std::string folder = JoinPath(dir_, summary.id);
  DemoEpisode episode;

  const std::string header_name = absl::StrCat(summary.id, "/", internal::kEpisodeFile);
  ASSIGN_OR_RETURN(std::string header_text,
                   internal::ReadFile(JoinPath(folder, internal::kEpisodeFile), header_name));
  ASSIGN_OR_RETURN(nlohmann::json header_json, internal::ParseJsonText(header_text, header_name));
  ASSIGN_OR_RETURN(episode.header, internal::ParseEpisodeHeader(header_json, header_name));
  const EpisodeHeader& h = episode.header;
  const std::string list_where = absl::StrCat(internal::kEpisodesFile, " line for ", summary.id);
  if (h.id != summary.id)
    return Mismatch(header_name, "id", absl::StrCat("\"", h.id, "\" is not its folder's name"));
  if (h.family != summary.family)
    return Mismatch(header_name, "family", absl::StrCat("differs from ", list_where));
  if (h.seed != summary.seed) return Mismatch(header_name, "seed", absl::StrCat("differs from ", list_where));
  if (h.split != summary.split)
    return Mismatch(header_name, "split", absl::StrCat("differs from ", list_where));
  if (h.instruction != summary.instruction) {
    return Mismatch(header_name, "instruction", absl::StrCat("differs from ", list_where));
  }

  const std::string steps_name = absl::StrCat(summary.id, "/", internal::kStepsFile);
  ASSIGN_OR_RETURN(std::string steps_text,
                   internal::ReadFile(JoinPath(folder, internal::kStepsFile), steps_name));
  ASSIGN_OR_RETURN(auto lines, JsonLines(steps_text, steps_name));
  if (static_cast<int>(lines.size()) != summary.steps) {
    return Mismatch(list_where, "steps",
                    absl::StrCat(summary.steps, ", but ", steps_name, " has ", lines.size(), " lines"));
  }
  for (const auto& [number, line] : lines) {
    const std::string where = absl::StrCat(steps_name, " line ", number);
    ASSIGN_OR_RETURN(nlohmann::json json, internal::ParseJsonText(line, where));
    ASSIGN_OR_RETURN(internal::StepRecord record, internal::ParseStep(json, where));
    const int expected = static_cast<int>(episode.steps.size());
    if (record.step.index != expected) {
      return Mismatch(where, "index", absl::StrCat(record.step.index, ", expected ", expected));
    }
    ASSIGN_OR_RETURN(std::string color_bytes, LoadChecked(folder, summary.id, record.color, where, "color"));
    ASSIGN_OR_RETURN(std::string depth_bytes, LoadChecked(folder, summary.id, record.depth, where, "depth"));
    const std::string color_name = absl::StrCat(summary.id, "/", record.color.file);
    const std::string depth_name = absl::StrCat(summary.id, "/", record.depth.file);
    observation::RgbdObservation& o = record.step.observation;
    ASSIGN_OR_RETURN(o.color_rgb8, internal::DecodeColorPng(color_bytes, color_name));
    ASSIGN_OR_RETURN(o.depth_m, internal::DecodeDepthPng(depth_bytes, depth_name));
    for (const auto& [image, name] :
         {std::pair<const cv::Mat*, const std::string*>{&o.color_rgb8, &color_name},
          {&o.depth_m, &depth_name}}) {
      if (image->cols != h.intrinsics.width_px || image->rows != h.intrinsics.height_px) {
        return absl::InvalidArgumentError(absl::StrCat(
            *name, ": ", image->cols, "x", image->rows, " differs from ", header_name,
            " camera.width x camera.height ", h.intrinsics.width_px, "x", h.intrinsics.height_px));
      }
    }
    o.intrinsics = h.intrinsics;
    o.camera_in_world = h.camera_in_world;
    o.cell_id = h.cell_id;
    episode.steps.push_back(std::move(record.step));
  }
  const std::optional<double>& last_reward = episode.steps.back().reward_after;
  if (last_reward != summary.final_reward) {
    return Mismatch(list_where, "final_reward",
                    absl::StrCat("differs from the last step's reward_after in ", steps_name));
  }
  return episode;
}

}  // namespace exs2d::demos
