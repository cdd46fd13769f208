// The recorder on the real simulated cell: one demonstration per family makes a dataset that passes the
// checker and reads back with what the episode really was; the output does not depend on the job count; bad
// options are refused before anything is simulated.
#include "tools/demos/demo_recorder.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/demos/dataset_check.h"
#include "common/demos/demo_dataset.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::demos {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string SourceDir() {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return root != nullptr ? root : ".";
}

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / absl::StrCat("exs2d_demo_recorder_test_", ::getpid(), "_", name);
  fs::remove_all(dir);
  return dir.string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

RecorderOptions Options(std::vector<std::string> families, int demos, int jobs) {
  RecorderOptions options;
  options.cell_file = SourceDir() + "/deploy/cells/sim_default.yaml";
  options.families = std::move(families);
  options.demos_per_family = demos;
  options.jobs = jobs;
  options.seed_start = 1;
  return options;
}

absl::StatusOr<RecordReport> RecordInto(const RecorderOptions& options, const std::string& dir) {
  auto recorder = DemoRecorder::Create(options);
  if (!recorder.ok()) return recorder.status();
  auto writer = DemoWriter::Create(dir, (*recorder)->MakeDatasetInfo("demo_recorder_test"));
  if (!writer.ok()) return writer.status();
  auto report =
      (*recorder)->Record(**writer, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  if (!report.ok()) return report.status();
  absl::Status closed = (*writer)->Close();
  if (!closed.ok()) return closed;
  return report;
}

// One demonstration per family (seed 1), recorded once for the suite with one job.
class DemoRecorderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(TempDir("all_families"));
    report_ =
        new absl::StatusOr<RecordReport>(RecordInto(Options(sim::tasks::TaskFamilyNames(), 1, 1), *dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete report_;
  }
  static std::string* dir_;
  static absl::StatusOr<RecordReport>* report_;
};

std::string* DemoRecorderTest::dir_ = nullptr;
absl::StatusOr<RecordReport>* DemoRecorderTest::report_ = nullptr;

TEST_F(DemoRecorderTest, OneDemonstrationPerFamilyPassesTheCheckerAndReadsBack) {
  const std::string& dir = *dir_;
  ASSERT_TRUE(report_->ok()) << report_->status();
  ASSERT_EQ((*report_)->families.size(), 4u);
  for (const FamilyReport& f : (*report_)->families) {
    EXPECT_EQ(f.recorded, 1) << f.family;
    EXPECT_EQ(f.skipped, 0) << f.family;
  }

  auto checked = CheckDataset(dir);
  ASSERT_TRUE(checked.ok()) << checked.status();
  EXPECT_EQ(checked->episodes, 4);

  auto dataset = DemoDataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  EXPECT_EQ(dataset->info().source, DemoSource::kSimOracle);
  EXPECT_EQ(dataset->info().split, "train");
  EXPECT_EQ(dataset->info().families, sim::tasks::TaskFamilyNames());
  for (size_t e = 0; e < dataset->episodes().size(); ++e) {
    auto episode = dataset->ReadEpisode(e);
    ASSERT_TRUE(episode.ok()) << episode.status();
    const EpisodeHeader& h = episode->header;
    SCOPED_TRACE(h.id);
    // The generator's episode for this seed: same instruction and subtask DAG, in order.
    auto family = sim::tasks::CreateTaskFamily(h.family);
    ASSERT_TRUE(family.ok());
    auto truth = (*family)->Generate({h.seed, sim::tasks::Split::kTrain, sim::tasks::kDefaultCellWorkspace});
    ASSERT_TRUE(truth.ok());
    EXPECT_EQ(h.instruction, truth->instruction);
    EXPECT_EQ(h.split, "train");
    EXPECT_EQ(h.cell_id, "sim_default");
    EXPECT_EQ(h.intrinsics.width_px, 640);
    EXPECT_EQ(h.intrinsics.height_px, 480);
    ASSERT_EQ(episode->steps.size(), truth->subtasks.size());
    EXPECT_GE(dataset->episodes()[e].final_reward.value_or(0.0), 0.99);
    double previous_reward = 0.0;
    for (size_t i = 0; i < episode->steps.size(); ++i) {
      const DemoStep& step = episode->steps[i];
      EXPECT_EQ(step.subtask.id, truth->subtasks[i].id);
      EXPECT_EQ(step.subtask.text, truth->subtasks[i].text);
      EXPECT_EQ(step.pick.object_id, truth->targets[i].object_id);
      EXPECT_EQ(step.place.object_id, truth->targets[i].target_object_id);
      EXPECT_EQ(step.truth.size(), truth->objects.size());
      EXPECT_EQ(step.reward_before.value_or(-1.0), previous_reward);
      previous_reward = step.reward_after.value_or(-1.0);
      // The picked object is where the truth says, and the pick point is on its top (within its footprint).
      const TruthObject* picked = nullptr;
      for (const TruthObject& object : step.truth) {
        if (object.id == step.pick.object_id) picked = &object;
      }
      ASSERT_NE(picked, nullptr);
      EXPECT_LT((step.pick.position_m.head<2>() - picked->position_m.head<2>()).norm(),
                0.5 * picked->size_m.head<2>().norm() + 1e-6);
      EXPECT_NEAR(step.pick.position_m.z(), picked->position_m.z() + picked->size_m.z(), 0.005);
      // A real camera image: the table, not one flat colour; depth valid and near the camera's height.
      cv::Scalar mean, stddev;
      cv::meanStdDev(step.observation.color_rgb8, mean, stddev);
      EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 5.0);
      double min_depth = 0, max_depth = 0;
      cv::minMaxLoc(step.observation.depth_m, &min_depth, &max_depth);
      EXPECT_GT(min_depth, 0.1);
      EXPECT_LT(max_depth, 3.0);
    }
    EXPECT_GE(previous_reward, 0.99);
  }
}

// Two worlds recording stack-blocks-in-zone seeds 1 and 2 at once write seed 1 byte for byte as the suite's
// one-job run did: parallel worlds do not disturb each other, and an episode depends only on its seed.
TEST_F(DemoRecorderTest, TheDatasetDoesNotDependOnTheJobCount) {
  ASSERT_TRUE(report_->ok()) << report_->status();
  const std::string two = TempDir("jobs2");
  auto report = RecordInto(Options({"stack-blocks-in-zone"}, 2, 2), two);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->families[0].recorded, 2);
  const fs::path episode = "stack-blocks-in-zone_000001";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(*dir_) / episode)) {
    const fs::path name = entry.path().filename();
    EXPECT_EQ(ReadText(entry.path().string()), ReadText((fs::path(two) / episode / name).string())) << name;
    ++files;
  }
  EXPECT_GE(files, 4);  // episode.json, steps.jsonl and two images per step
  EXPECT_TRUE(CheckDataset(two).ok());
  fs::remove_all(two);
}

TEST(DemoRecorderOptionsTest, RefusesBadOptionsNamingThem) {
  RecorderOptions options = Options({"stack-blocks-in-zone"}, 1, 1);
  options.split = "eval";
  auto recorder = DemoRecorder::Create(options);
  EXPECT_EQ(recorder.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(recorder.status().message()), HasSubstr("allow_eval_split"));
  options = Options({"stack-blocks"}, 1, 1);
  EXPECT_THAT(std::string(DemoRecorder::Create(options).status().message()), HasSubstr("family:"));
  options = Options({"stack-blocks-in-zone"}, 0, 1);
  EXPECT_THAT(std::string(DemoRecorder::Create(options).status().message()), HasSubstr("demos:"));
  options = Options({"stack-blocks-in-zone"}, 1, 17);
  EXPECT_THAT(std::string(DemoRecorder::Create(options).status().message()), HasSubstr("jobs:"));
  options = Options({"stack-blocks-in-zone"}, 1, 1);
  options.split = "val";
  EXPECT_THAT(std::string(DemoRecorder::Create(options).status().message()), HasSubstr("split:"));
}

}  // namespace
}  // namespace exs2d::demos
