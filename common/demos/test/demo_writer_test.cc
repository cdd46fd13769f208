// DemoWriter -> DemoDataset round trip (images bit-exact, numbers exact) and the writer's refusals.
#include "common/demos/demo_writer.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_dataset.h"
#include "common/demos/test/demo_test_data.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::demos {
namespace {

using testing::FreshTempDir;
using ::testing::HasSubstr;
using testing::MakeHeader;
using testing::MakeInfo;
using testing::MakeStep;

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

void ExpectSameRef(const domain::ObjectRef& a, const domain::ObjectRef& b) {
  EXPECT_EQ(a.object_id, b.object_id);
  EXPECT_EQ(a.category, b.category);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.description, b.description);
}

void ExpectSameStep(const DemoStep& written, const DemoStep& read) {
  EXPECT_EQ(read.index, written.index);
  EXPECT_TRUE(SameImage(read.observation.color_rgb8, written.observation.color_rgb8));
  EXPECT_TRUE(SameImage(read.observation.depth_m, written.observation.depth_m));
  EXPECT_EQ(read.observation.capture_time, written.observation.capture_time);
  EXPECT_EQ(read.observation.cell_id, written.observation.cell_id);
  EXPECT_EQ(read.subtask.id, written.subtask.id);
  EXPECT_EQ(read.subtask.text, written.subtask.text);
  ExpectSameRef(read.subtask.pick, written.subtask.pick);
  ExpectSameRef(read.subtask.target, written.subtask.target);
  EXPECT_EQ(read.subtask.predecessors, written.subtask.predecessors);
  for (const auto& [r, w] : {std::pair<const DemoPose*, const DemoPose*>{&read.pick, &written.pick},
                             {&read.place, &written.place}}) {
    EXPECT_EQ(r->position_m, w->position_m);  // exact: JSON keeps the shortest round-trip form
    EXPECT_EQ(r->yaw_rad, w->yaw_rad);
    EXPECT_EQ(r->object_id, w->object_id);
  }
  ASSERT_EQ(read.truth.size(), written.truth.size());
  for (size_t i = 0; i < read.truth.size(); ++i) {
    const TruthObject& r = read.truth[i];
    const TruthObject& w = written.truth[i];
    EXPECT_EQ(r.id, w.id);
    EXPECT_EQ(r.category, w.category);
    EXPECT_EQ(r.color, w.color);
    EXPECT_EQ(r.label, w.label);
    EXPECT_EQ(r.description, w.description);
    EXPECT_EQ(r.movable, w.movable);
    EXPECT_EQ(r.position_m, w.position_m);
    EXPECT_EQ(r.yaw_rad, w.yaw_rad);
    EXPECT_EQ(r.size_m, w.size_m);
  }
  EXPECT_EQ(read.reward_before, written.reward_before);
  EXPECT_EQ(read.reward_after, written.reward_after);
}

TEST(DemoWriterTest, RoundTripIsIdentical) {
  const std::string dir = FreshTempDir("round_trip");
  testing::WriteSmallDataset(dir);
  auto dataset = DemoDataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const DatasetInfo info = MakeInfo();
  EXPECT_EQ(dataset->info().source, info.source);
  EXPECT_EQ(dataset->info().split, info.split);
  EXPECT_EQ(dataset->info().seed, info.seed);
  EXPECT_EQ(dataset->info().families, info.families);
  EXPECT_EQ(dataset->info().created_by, info.created_by);
  EXPECT_EQ(dataset->total_steps(), 5);
  ASSERT_EQ(dataset->episodes().size(), 2u);
  const std::pair<std::string, std::string> episodes[] = {{"ep_a", "blocks-in-bowls"},
                                                          {"ep_b", "assemble-kit"}};
  for (size_t e = 0; e < 2; ++e) {
    const EpisodeHeader header = MakeHeader(episodes[e].first, episodes[e].second, 11 + e);
    const EpisodeSummary& summary = dataset->episodes()[e];
    EXPECT_EQ(summary.id, header.id);
    EXPECT_EQ(summary.family, header.family);
    EXPECT_EQ(summary.seed, header.seed);
    EXPECT_EQ(summary.instruction, header.instruction);
    EXPECT_EQ(summary.steps, e == 0 ? 3 : 2);
    EXPECT_EQ(summary.final_reward, MakeStep(header, summary.steps - 1).reward_after);
    auto episode = dataset->ReadEpisode(e);
    ASSERT_TRUE(episode.ok()) << episode.status();
    const EpisodeHeader& h = episode->header;
    EXPECT_EQ(h.id, header.id);
    EXPECT_EQ(h.family, header.family);
    EXPECT_EQ(h.seed, header.seed);
    EXPECT_EQ(h.split, header.split);
    EXPECT_EQ(h.instruction, header.instruction);
    EXPECT_EQ(h.cell_id, header.cell_id);
    EXPECT_EQ(h.workspace.x_min_m, header.workspace.x_min_m);
    EXPECT_EQ(h.workspace.z_max_m, header.workspace.z_max_m);
    EXPECT_EQ(h.intrinsics.width_px, header.intrinsics.width_px);
    EXPECT_EQ(h.intrinsics.height_px, header.intrinsics.height_px);
    EXPECT_EQ(h.intrinsics.fx_px, header.intrinsics.fx_px);
    EXPECT_EQ(h.intrinsics.cy_px, header.intrinsics.cy_px);
    EXPECT_EQ(h.intrinsics.depth_max_m, header.intrinsics.depth_max_m);
    EXPECT_EQ(h.camera_in_world.translation(), header.camera_in_world.translation());
    // The rotation is stored as a quaternion: exact to rounding.
    EXPECT_TRUE(h.camera_in_world.linear().isApprox(header.camera_in_world.linear(), 1e-14));
    ASSERT_EQ(episode->steps.size(), static_cast<size_t>(summary.steps));
    for (int i = 0; i < summary.steps; ++i) {
      SCOPED_TRACE(absl::StrCat(header.id, " step ", i));
      const DemoStep written = MakeStep(header, i);
      const DemoStep& read = episode->steps[i];
      ExpectSameStep(written, read);
      EXPECT_EQ(read.observation.intrinsics.fx_px, header.intrinsics.fx_px);
      EXPECT_TRUE(read.observation.camera_in_world.isApprox(header.camera_in_world, 1e-14));
    }
  }
  EXPECT_EQ(dataset->ReadEpisode(2).status().code(), absl::StatusCode::kOutOfRange);
}

TEST(DemoWriterTest, KinestheticStepWithoutTruthOrRewardRoundTrips) {
  const std::string dir = FreshTempDir("kinesthetic");
  DatasetInfo info = MakeInfo();
  info.source = DemoSource::kKinesthetic;
  info.families = {};
  auto writer = DemoWriter::Create(dir, info);
  ASSERT_TRUE(writer.ok()) << writer.status();
  EpisodeHeader header = MakeHeader("towel_0001", "fold-towel", 0);
  ASSERT_TRUE((*writer)->BeginEpisode(header).ok());
  DemoStep step = MakeStep(header, 0);
  step.truth.clear();
  step.reward_before.reset();
  step.reward_after.reset();
  ASSERT_TRUE((*writer)->AddStep(step).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto dataset = DemoDataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  EXPECT_EQ(dataset->info().source, DemoSource::kKinesthetic);
  EXPECT_EQ(dataset->info().families, std::vector<std::string>{"fold-towel"});  // added from the episode
  EXPECT_FALSE(dataset->episodes()[0].final_reward.has_value());
  auto episode = dataset->ReadEpisode(0);
  ASSERT_TRUE(episode.ok()) << episode.status();
  ExpectSameStep(step, episode->steps[0]);
}

TEST(DemoWriterTest, DepthIsStoredInTenthsOfAMillimetreAndNonFiniteAsInvalid) {
  const std::string dir = FreshTempDir("depth");
  auto writer = DemoWriter::Create(dir, MakeInfo());
  ASSERT_TRUE(writer.ok());
  const EpisodeHeader header = MakeHeader("ep", "blocks-in-bowls", 3);
  ASSERT_TRUE((*writer)->BeginEpisode(header).ok());
  DemoStep step = MakeStep(header, 0);
  cv::RNG rng(5);
  rng.fill(step.observation.depth_m, cv::RNG::UNIFORM, 0.3, 1.9);  // off the grid
  step.observation.depth_m.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  step.observation.depth_m.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  ASSERT_TRUE((*writer)->AddStep(step).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto dataset = DemoDataset::Open(dir);
  ASSERT_TRUE(dataset.ok());
  auto episode = dataset->ReadEpisode(0);
  ASSERT_TRUE(episode.ok()) << episode.status();
  const cv::Mat& read = episode->steps[0].observation.depth_m;
  EXPECT_EQ(read.at<float>(0, 0), 0.0f);
  EXPECT_EQ(read.at<float>(0, 1), 0.0f);
  double worst = 0.0;
  for (int r = 0; r < read.rows; ++r) {
    for (int c = (r == 0 ? 2 : 0); c < read.cols; ++c) {
      worst =
          std::max(worst, std::abs(double{read.at<float>(r, c)} - step.observation.depth_m.at<float>(r, c)));
    }
  }
  EXPECT_LE(worst, 0.5 * kDepthScaleM + 1e-6);
  EXPECT_GT(worst, 0.0);  // it really is quantised
}

TEST(DemoWriterTest, UnclosedDatasetIsNotValid) {
  const std::string dir = FreshTempDir("unclosed");
  {
    auto writer = DemoWriter::Create(dir, MakeInfo());
    ASSERT_TRUE(writer.ok());
    const EpisodeHeader header = MakeHeader("ep", "blocks-in-bowls", 3);
    ASSERT_TRUE((*writer)->BeginEpisode(header).ok());
    ASSERT_TRUE((*writer)->AddStep(MakeStep(header, 0)).ok());
    ASSERT_TRUE((*writer)->EndEpisode().ok());
  }  // destroyed without Close, as after a crash
  auto dataset = DemoDataset::Open(dir);
  EXPECT_EQ(dataset.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(dataset.status().message()), HasSubstr("dataset.json"));
}

TEST(DemoWriterTest, RefusesANonEmptyFolder) {
  const std::string dir = FreshTempDir("non_empty");
  std::ofstream(dir + "/something") << "x";
  auto writer = DemoWriter::Create(dir, MakeInfo());
  EXPECT_EQ(writer.status().code(), absl::StatusCode::kAlreadyExists);
}

TEST(DemoWriterTest, RefusesCallsOutOfOrder) {
  auto writer = DemoWriter::Create(FreshTempDir("order"), MakeInfo());
  ASSERT_TRUE(writer.ok());
  const EpisodeHeader header = MakeHeader("ep", "blocks-in-bowls", 3);
  EXPECT_EQ((*writer)->AddStep(MakeStep(header, 0)).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*writer)->EndEpisode().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*writer)->BeginEpisode(header).ok());
  EXPECT_EQ((*writer)->EndEpisode().code(), absl::StatusCode::kFailedPrecondition);  // no steps
  EXPECT_EQ((*writer)->Close().code(), absl::StatusCode::kFailedPrecondition);       // episode open
  ASSERT_TRUE((*writer)->AddStep(MakeStep(header, 0)).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ((*writer)->BeginEpisode(MakeHeader("ep2", "blocks-in-bowls", 4)).code(),
            absl::StatusCode::kFailedPrecondition);
}

// Each bad input is INVALID_ARGUMENT naming its field.
TEST(DemoWriterTest, RefusesBadInputNamingTheField) {
  auto writer = DemoWriter::Create(FreshTempDir("bad_input"), MakeInfo());
  ASSERT_TRUE(writer.ok());
  auto expect_invalid = [](const absl::Status& status, const std::string& field) {
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
    EXPECT_THAT(std::string(status.message()), HasSubstr(field)) << status;
  };
  EpisodeHeader header = MakeHeader("../escape", "blocks-in-bowls", 3);
  expect_invalid((*writer)->BeginEpisode(header), "header.id");
  header = MakeHeader("ep", "blocks-in-bowls", 3);
  header.split = "eval";
  expect_invalid((*writer)->BeginEpisode(header), "header.split");
  header = MakeHeader("ep", "blocks-in-bowls", 3);
  header.intrinsics.fx_px = std::nan("");
  expect_invalid((*writer)->BeginEpisode(header), "header.intrinsics.fx_px");
  header = MakeHeader("ep", "blocks-in-bowls", 3);
  header.workspace.z_max_m = -1.0;
  expect_invalid((*writer)->BeginEpisode(header), "header.workspace.z_min_m/z_max_m");
  header = MakeHeader("ep", "blocks-in-bowls", 3);
  ASSERT_TRUE((*writer)->BeginEpisode(header).ok());

  DemoStep step = MakeStep(header, 1);
  expect_invalid((*writer)->AddStep(step), "step.index");
  step = MakeStep(header, 0);
  step.pick.position_m.y() = std::numeric_limits<double>::infinity();
  expect_invalid((*writer)->AddStep(step), "step.pick.position_m[1]");
  step = MakeStep(header, 0);
  step.truth[2].yaw_rad = std::nan("");
  expect_invalid((*writer)->AddStep(step), "step.truth[2].yaw_rad");
  step = MakeStep(header, 0);
  step.reward_after = 1.5;
  expect_invalid((*writer)->AddStep(step), "step.reward_after");
  step = MakeStep(header, 0);
  step.observation.color_rgb8 = cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0));
  expect_invalid((*writer)->AddStep(step), "step.observation.color_rgb8");
  step = MakeStep(header, 0);
  step.observation.depth_m.at<float>(3, 4) = -0.5f;
  expect_invalid((*writer)->AddStep(step), "step.observation.depth_m");
  step = MakeStep(header, 0);
  step.observation.depth_m.at<float>(3, 4) = 7.0f;
  expect_invalid((*writer)->AddStep(step), "step.observation.depth_m");
  step = MakeStep(header, 0);
  step.observation.intrinsics.cx_px += 1.0;
  expect_invalid((*writer)->AddStep(step), "step.observation.intrinsics");
  step = MakeStep(header, 0);
  step.observation.camera_in_world.translation().z() += 0.01;
  expect_invalid((*writer)->AddStep(step), "step.observation.camera_in_world");
  ASSERT_TRUE((*writer)->AddStep(MakeStep(header, 0)).ok());
  ASSERT_TRUE((*writer)->EndEpisode().ok());
  expect_invalid((*writer)->BeginEpisode(header), "header.id");  // repeats
}

}  // namespace
}  // namespace exs2d::demos
