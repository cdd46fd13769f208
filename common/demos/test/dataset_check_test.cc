// CheckDataset refuses each kind of damage, naming the file and the field: a damaged copy of a valid dataset
// per case, made in a temporary folder.
#include "common/demos/dataset_check.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "common/demos/test/demo_test_data.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::demos {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using nlohmann::json;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// FNV-1a 64 as the format defines it (README.md), written out again here so the test checks the definition.
std::string Fnv(const std::string& bytes) {
  uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) hash = (hash ^ c) * 0x100000001b3ull;
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(hash));
  return out;
}

class DatasetCheckTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pristine_ = new std::string(testing::FreshTempDir("pristine"));
    testing::WriteSmallDataset(*pristine_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*pristine_);
    delete pristine_;
  }

  // A fresh copy of the valid dataset to damage.
  std::string Copy() {
    const std::string dir = testing::FreshTempDir("damaged");
    fs::copy(*pristine_, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return dir;
  }

  // Replaces line `line` (1-based) of a JSON-lines file by edit(json) dumped, with `raw` text substitutions
  // applied after dumping (to write what nlohmann cannot, such as 1e999).
  static void EditLine(const std::string& path, int line, const std::function<void(json&)>& edit,
                       const std::vector<std::pair<std::string, std::string>>& raw = {}) {
    std::vector<std::string> lines = absl::StrSplit(ReadText(path), '\n');
    json value = json::parse(lines[line - 1]);
    edit(value);
    lines[line - 1] = absl::StrReplaceAll(value.dump(), raw);
    WriteText(path, absl::StrJoin(lines, "\n"));
  }

  // Rewrites an image file and updates its size and checksum in steps.jsonl (so only the image is wrong).
  static void ReplaceImage(const std::string& dir, int line, const std::string& key, const std::string& bytes) {
    const std::string steps = dir + "/ep_a/steps.jsonl";
    std::string file;
    EditLine(steps, line, [&](json& j) {
      file = j[key]["file"];
      j[key]["bytes"] = bytes.size();
      j[key]["fnv1a64"] = Fnv(bytes);
    });
    WriteText(dir + "/ep_a/" + file, bytes);
  }

  static void ExpectRefused(const std::string& dir, absl::StatusCode code, const std::string& file,
                            const std::string& field) {
    auto result = CheckDataset(dir);
    ASSERT_FALSE(result.ok()) << "accepted a damaged dataset";
    EXPECT_EQ(result.status().code(), code) << result.status();
    EXPECT_THAT(std::string(result.status().message()), AllOf(HasSubstr(file), HasSubstr(field))) << result.status();
  }

  static std::string* pristine_;
};

std::string* DatasetCheckTest::pristine_ = nullptr;

TEST_F(DatasetCheckTest, AcceptsTheValidDatasetWithItsCounts) {
  auto summary = CheckDataset(*pristine_);
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->episodes, 2);
  EXPECT_EQ(summary->steps, 5);
  EXPECT_EQ(summary->episodes_per_family.at("blocks-in-bowls"), 1);
  EXPECT_EQ(summary->episodes_per_family.at("assemble-kit"), 1);
}

TEST_F(DatasetCheckTest, ChecksumMatchesTheFormatsDefinition) {
  const std::string bytes = ReadText(*pristine_ + "/ep_a/step_000_color.png");
  const std::string steps = ReadText(*pristine_ + "/ep_a/steps.jsonl");
  const json line = json::parse(steps.substr(0, steps.find('\n')));
  EXPECT_EQ(line["color"]["fnv1a64"], Fnv(bytes));
  EXPECT_EQ(line["color"]["bytes"], bytes.size());
  // FNV-1a 64 test vector: "a" -> af63dc4c8601ec8c.
  EXPECT_EQ(Fnv("a"), "af63dc4c8601ec8c");
}

TEST_F(DatasetCheckTest, MissingImageFile) {
  const std::string dir = Copy();
  fs::remove(dir + "/ep_a/step_001_depth.png");
  ExpectRefused(dir, absl::StatusCode::kNotFound, "ep_a/step_001_depth.png", "missing file");
}

TEST_F(DatasetCheckTest, MissingDatasetJson) {
  const std::string dir = Copy();
  fs::remove(dir + "/dataset.json");
  ExpectRefused(dir, absl::StatusCode::kNotFound, "dataset.json", "missing file");
}

TEST_F(DatasetCheckTest, MissingStepsFile) {
  const std::string dir = Copy();
  fs::remove(dir + "/ep_b/steps.jsonl");
  ExpectRefused(dir, absl::StatusCode::kNotFound, "ep_b/steps.jsonl", "missing file");
}

TEST_F(DatasetCheckTest, TruncatedPng) {
  const std::string dir = Copy();
  const std::string path = dir + "/ep_a/step_002_color.png";
  const std::string bytes = ReadText(path);
  WriteText(path, bytes.substr(0, bytes.size() / 2));
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "ep_a/step_002_color.png", "color.bytes");
}

TEST_F(DatasetCheckTest, TruncatedPngWithMatchingMetadataDoesNotDecode) {
  const std::string dir = Copy();
  const std::string bytes = ReadText(dir + "/ep_a/step_001_depth.png");
  ReplaceImage(dir, 2, "depth", bytes.substr(0, bytes.size() / 2));
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "ep_a/step_001_depth.png", "does not decode");
}

TEST_F(DatasetCheckTest, UndecodableImage) {
  const std::string dir = Copy();
  ReplaceImage(dir, 1, "color", "this is not a PNG file at all");
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "ep_a/step_000_color.png", "not a PNG");
}

TEST_F(DatasetCheckTest, DepthStoredAsColour) {
  const std::string dir = Copy();
  ReplaceImage(dir, 1, "depth", ReadText(dir + "/ep_a/step_000_color.png"));
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "ep_a/step_000_depth.png", "16-bit");
}

TEST_F(DatasetCheckTest, ImageSizeDiffersFromIntrinsics) {
  const std::string dir = Copy();
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(48, 63, CV_8UC3, cv::Scalar(1, 2, 3)), png);
  ReplaceImage(dir, 3, "color", std::string(png.begin(), png.end()));
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/step_002_color.png", "camera.width");
}

TEST_F(DatasetCheckTest, ChecksumMismatch) {
  const std::string dir = Copy();
  const std::string path = dir + "/ep_b/step_001_color.png";
  std::string bytes = ReadText(path);
  bytes[bytes.size() / 2] ^= 0x5a;  // same size, one byte flipped
  WriteText(path, bytes);
  ExpectRefused(dir, absl::StatusCode::kDataLoss, "ep_b/step_001_color.png", "color.fnv1a64");
}

// A non-finite number reaches a JSON file as null (nlohmann::json and others write NaN and infinities so), as
// a NaN / Infinity literal (Python's json), or as an overflowing literal.
TEST_F(DatasetCheckTest, NonFiniteNumberWrittenAsNull) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_a/steps.jsonl", 2, [](json& j) { j["pick"]["yaw_rad"] = std::nan(""); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 2", "pick.yaw_rad: null");
}

TEST_F(DatasetCheckTest, NonFiniteNumberAsLiteral) {
  for (const std::string literal : {"NaN", "Infinity", "1e999"}) {
    const std::string dir = Copy();
    EditLine(dir + "/ep_a/steps.jsonl", 2, [](json& j) { j["place"]["yaw_rad"] = "X"; }, {{"\"X\"", literal}});
    ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 2", "not valid JSON");
  }
}

TEST_F(DatasetCheckTest, NullWhereANumberIsRequired) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_a/steps.jsonl", 1, [](json& j) { j["truth"][1]["position_m"][2] = nullptr; });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 1", "truth[1].position_m[2]");
}

TEST_F(DatasetCheckTest, MissingKey) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_b/steps.jsonl", 2, [](json& j) { j.erase("place"); });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_b/steps.jsonl line 2", "place: missing key");
}

TEST_F(DatasetCheckTest, MissingKeyInEpisodeJson) {
  const std::string dir = Copy();
  json header = json::parse(ReadText(dir + "/ep_b/episode.json"));
  header["camera"].erase("fx_px");
  WriteText(dir + "/ep_b/episode.json", header.dump(2));
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_b/episode.json", "camera.fx_px: missing key");
}

TEST_F(DatasetCheckTest, StepCountDiffersFromStepsFile) {
  const std::string dir = Copy();
  const std::string path = dir + "/ep_a/steps.jsonl";
  std::vector<std::string> lines = absl::StrSplit(ReadText(path), '\n', absl::SkipEmpty());
  lines.pop_back();
  WriteText(path, absl::StrJoin(lines, "\n") + "\n");
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "episodes.jsonl line for ep_a", "steps: 3, but");
}

TEST_F(DatasetCheckTest, CutOffLastLine) {
  const std::string dir = Copy();
  const std::string path = dir + "/ep_a/steps.jsonl";
  const std::string text = ReadText(path);
  WriteText(path, text.substr(0, text.size() - 40));
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl", "not terminated");
}

TEST_F(DatasetCheckTest, EpisodeCountDiffersFromDatasetJson) {
  const std::string dir = Copy();
  json dataset = json::parse(ReadText(dir + "/dataset.json"));
  dataset["episodes"] = 3;
  WriteText(dir + "/dataset.json", dataset.dump());
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "dataset.json", "episodes: 3, but episodes.jsonl lists 2");
}

TEST_F(DatasetCheckTest, UnknownFormat) {
  const std::string dir = Copy();
  json dataset = json::parse(ReadText(dir + "/dataset.json"));
  dataset["format"] = "ravens";
  WriteText(dir + "/dataset.json", dataset.dump());
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "dataset.json", "format");
}

TEST_F(DatasetCheckTest, UnknownVersion) {
  const std::string dir = Copy();
  json dataset = json::parse(ReadText(dir + "/dataset.json"));
  dataset["version"] = 2;
  WriteText(dir + "/dataset.json", dataset.dump());
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "dataset.json", "version: version 2 is not supported");
}

TEST_F(DatasetCheckTest, NotJson) {
  const std::string dir = Copy();
  WriteText(dir + "/ep_b/episode.json", "{\"id\": \"ep_b\",");
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_b/episode.json", "not valid JSON");
}

TEST_F(DatasetCheckTest, FileNameLeavingTheEpisodeFolder) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_a/steps.jsonl", 1, [](json& j) { j["color"]["file"] = "../ep_b/step_000_color.png"; });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 1", "color.file");
}

TEST_F(DatasetCheckTest, StepIndexOutOfOrder) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_a/steps.jsonl", 2, [](json& j) { j["index"] = 5; });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 2", "index: 5, expected 1");
}

TEST_F(DatasetCheckTest, PredecessorNotDoneEarlier) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_a/steps.jsonl", 2, [](json& j) { j["subtask"]["predecessors"] = {"s3"}; });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/steps.jsonl line 2", "subtask.predecessors[0]");
}

TEST_F(DatasetCheckTest, UnknownCategory) {
  const std::string dir = Copy();
  EditLine(dir + "/ep_b/steps.jsonl", 1, [](json& j) { j["subtask"]["target"]["category"] = "teapot"; });
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_b/steps.jsonl line 1", "subtask.target.category");
}

TEST_F(DatasetCheckTest, EpisodeJsonContradictsItsListLine) {
  const std::string dir = Copy();
  json header = json::parse(ReadText(dir + "/ep_a/episode.json"));
  header["seed"] = 99;
  WriteText(dir + "/ep_a/episode.json", header.dump(2));
  ExpectRefused(dir, absl::StatusCode::kInvalidArgument, "ep_a/episode.json", "seed");
}

}  // namespace
}  // namespace exs2d::demos
