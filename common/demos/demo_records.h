// Internal to exs2d::common::demos: the JSON form of every record of the exs2d-demos format (README.md), its
// file names, the image checksum, and the checks that a record read back is well-formed. DemoWriter writes
// with the To* functions, DemoDataset and CheckDataset read with the Parse* functions, so the writer and the
// reader cannot disagree on a key.
//
// Errors from Parse*: INVALID_ARGUMENT "<where>: <field>: <what>", where `where` names the file (and line),
// `field` the dotted key path ("pick.position_m[2]"): a missing key, a wrong type, a non-finite number, a
// value out of range, an unknown enum name.
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_DEMOS_DEMO_RECORDS_H_
#define EXS2D_COMMON_DEMOS_DEMO_RECORDS_H_

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/demos/demo_types.h"

namespace exs2d::demos::internal {

inline constexpr absl::string_view kDatasetFile = "dataset.json";
inline constexpr absl::string_view kEpisodesFile = "episodes.jsonl";
inline constexpr absl::string_view kEpisodeFile = "episode.json";
inline constexpr absl::string_view kStepsFile = "steps.jsonl";

// "step_007_color.png" / "step_007_depth.png" (at least three digits).
std::string ColorFileName(int index);
std::string DepthFileName(int index);

// FNV-1a 64-bit of the bytes, as 16 lower-case hex digits.
std::string Fnv1a64Hex(absl::string_view bytes);

// A file's name inside an episode folder, size and checksum, as steps.jsonl records it.
struct ImageFileRef {
  std::string file;
  int64_t bytes = 0;
  std::string fnv1a64;
};

// A parsed line of steps.jsonl, images not yet loaded.
struct StepRecord {
  DemoStep step;  // observation: only capture_time set.
  ImageFileRef color;
  ImageFileRef depth;
};

// dataset.json with its counts.
struct DatasetRecord {
  DatasetInfo info;
  int64_t episodes = 0;
  int64_t steps = 0;
};

// An episode id usable as a folder name: [A-Za-z0-9_.-]+, not "." or "..". INVALID_ARGUMENT naming `field`.
absl::Status ValidateEpisodeId(absl::string_view id, absl::string_view field);
// A file name inside an episode folder: the same characters, so that no recorded name leaves the folder.
absl::Status ValidatePlainFileName(absl::string_view name, absl::string_view field);

// Values that would not survive JSON (non-finite numbers: nlohmann writes them as null) or are out of
// their domain. INVALID_ARGUMENT "<field>: ..." naming the first offender.
absl::Status ValidateHeader(const EpisodeHeader& header, absl::string_view field);
absl::Status ValidateStepValues(const DemoStep& step, absl::string_view field);

nlohmann::json ToJson(const DatasetRecord& dataset);
nlohmann::json ToJson(const EpisodeSummary& summary);
nlohmann::json ToJson(const EpisodeHeader& header);
nlohmann::json ToJson(const StepRecord& step);

absl::StatusOr<DatasetRecord> ParseDataset(const nlohmann::json& json, absl::string_view where);
absl::StatusOr<EpisodeSummary> ParseEpisodeSummary(const nlohmann::json& json, absl::string_view where);
absl::StatusOr<EpisodeHeader> ParseEpisodeHeader(const nlohmann::json& json, absl::string_view where);
absl::StatusOr<StepRecord> ParseStep(const nlohmann::json& json, absl::string_view where);

// Parses one JSON document without exceptions; INVALID_ARGUMENT "<where>: not valid JSON: ..." otherwise.
absl::StatusOr<nlohmann::json> ParseJsonText(absl::string_view text, absl::string_view where);

}  // namespace exs2d::demos::internal

#endif  // EXS2D_COMMON_DEMOS_DEMO_RECORDS_H_
