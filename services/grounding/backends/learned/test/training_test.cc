// Training end to end on two recorded demonstrations (synthetic renders written with the demonstration
// writer and read back through the dataset reader): the loss falls, the model file loads, and the learned
// backend grounds with it.
#include <filesystem>

#include <gtest/gtest.h>

#include "common/demos/demo_dataset.h"
#include "common/demos/demo_writer.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/backends/learned/training/trainer.h"
#include "services/grounding/backends/learned/training/training_set.h"
#include "services/grounding/test/synthetic_renderer.h"
#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding::learned {
namespace {

using testing::SyntheticScene;

observation::DecodedObservation Decoded(const Observation& o) {
  observation::DecodedObservation d;
  d.color_rgb8 = o.color;
  d.depth_m = o.depth;
  d.intrinsics = {o.color.cols, o.color.rows, o.intrinsics.fx, o.intrinsics.fy, o.intrinsics.cx, o.intrinsics.cy, 0.05, 3.0};
  d.camera_in_world = o.world_from_camera;
  d.capture_time = absl::FromUnixSeconds(1700000000);
  return d;
}

domain::Subtask BlockToBowl(const std::string& id, const std::string& color) {
  domain::Subtask s;
  s.id = id;
  s.text = "put the " + color + " block in the " + color + " bowl";
  s.pick.category = domain::ObjectCategory::kBlock;
  s.pick.color = color;
  s.target.category = domain::ObjectCategory::kBowl;
  s.target.color = color;
  return s;
}

struct Layout {
  Eigen::Vector2d red_block, blue_block, red_bowl, blue_bowl;
};

// One blocks-in-bowls episode of two steps: the red block into the red bowl, then the blue one.
absl::Status WriteEpisode(demos::DemoWriter& writer, const std::string& id, const Layout& l) {
  const testing::CameraSetup camera = testing::DefaultCellCamera();
  const WorkspaceBounds w = testing::DefaultCellWorkspace();
  demos::EpisodeHeader header;
  header.id = id;
  header.family = "blocks-in-bowls";
  header.split = "train";
  header.instruction = "put the blocks in the bowls with matching colors";
  header.workspace = {w.x_min_m, w.x_max_m, w.y_min_m, w.y_max_m, w.z_min_m, w.z_max_m};
  header.intrinsics = {camera.width, camera.height, camera.intrinsics.fx, camera.intrinsics.fy,
                       camera.intrinsics.cx, camera.intrinsics.cy, 0.05, 3.0};
  header.camera_in_world = camera.world_from_camera;
  RETURN_IF_ERROR(writer.BeginEpisode(header));
  const double block = testing::kBlockSizeM, floor = testing::kBowlFloorM;
  for (int step = 0; step < 2; ++step) {
    SyntheticScene scene;
    scene.AddBowl("red", l.red_bowl.x(), l.red_bowl.y()).AddBowl("blue", l.blue_bowl.x(), l.blue_bowl.y());
    if (step == 0) {
      scene.AddBlock("red", l.red_block.x(), l.red_block.y(), 0.0);
    } else {
      scene.AddBlock("red", l.red_bowl.x(), l.red_bowl.y(), 0.0, floor);
    }
    scene.AddBlock("blue", l.blue_block.x(), l.blue_block.y(), 0.0);
    demos::DemoStep s;
    s.index = step;
    s.observation = Decoded(testing::RenderScene(scene.boxes(), camera));
    s.subtask = BlockToBowl(step == 0 ? "s1" : "s2", step == 0 ? "red" : "blue");
    const Eigen::Vector2d from = step == 0 ? l.red_block : l.blue_block;
    const Eigen::Vector2d to = step == 0 ? l.red_bowl : l.blue_bowl;
    s.pick.position_m = Eigen::Vector3d(from.x(), from.y(), block);
    s.place.position_m = Eigen::Vector3d(to.x(), to.y(), floor + block);
    RETURN_IF_ERROR(writer.AddStep(s));
  }
  return writer.EndEpisode();
}

TEST(LearnedTrainingTest, TwoDemonstrationsTrainAModelThatLoadsAndGrounds) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("exs2d_learned_training_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  demos::DatasetInfo info;
  info.families = {"blocks-in-bowls"};
  info.created_by = "training_test";
  absl::StatusOr<std::unique_ptr<demos::DemoWriter>> writer = demos::DemoWriter::Create((dir / "demos").string(), info);
  ASSERT_TRUE(writer.ok()) << writer.status();
  absl::Status written = WriteEpisode(**writer, "e0", {{0.22, 0.10}, {0.30, -0.05}, {0.38, -0.25}, {0.40, 0.28}});
  ASSERT_TRUE(written.ok()) << written;
  written = WriteEpisode(**writer, "e1", {{0.35, -0.30}, {0.25, 0.30}, {0.25, 0.05}, {0.38, -0.10}});
  ASSERT_TRUE(written.ok()) << written;
  written = (*writer)->Close();
  ASSERT_TRUE(written.ok()) << written;

  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open((dir / "demos").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  std::unique_ptr<ClassicalGrounder> detection = *ClassicalGrounder::Create();
  TrainingSetOptions set_options;
  set_options.rotations = 8;
  TrainingSet set;
  ASSERT_TRUE(AppendTrainingSet(*dataset, *detection, set_options, set).ok());
  ASSERT_EQ(set.samples.size(), 4u);
  EXPECT_TRUE(set.skipped.empty());
  EXPECT_EQ(set.samples[0].rotation_bin, 0);
  std::vector<domain::Subtask> subtasks;
  for (const TrainingSample& s : set.samples) subtasks.push_back(s.subtask);
  const SubtaskVocabulary vocabulary = SubtaskVocabulary::Build(subtasks);
  ASSERT_TRUE(AssignTokens(vocabulary, set.samples).ok());

  TrainerOptions options;
  options.out_dir = (dir / "model").string();
  options.epochs = 12;
  options.batch_size = 4;
  options.learning_rate = 3e-3;
  options.max_rotation_rad = 0.0;
  options.max_shift_px = 0.0;
  options.threads = 2;
  options.shape.rotations = 8;
  options.shape.crop_px = 32;
  options.quiet = true;
  const std::vector<TrainingSample> samples = set.samples;
  absl::StatusOr<TrainingReport> report = Train(samples, vocabulary, options);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->epochs.size(), 12u);
  EXPECT_TRUE(report->validation_is_training_set);  // One family, two episodes: none can be held out.
  EXPECT_LT(report->epochs.back().train_loss, 0.8 * report->epochs.front().train_loss);
  EXPECT_TRUE(std::filesystem::exists(dir / "model" / "loss_curve.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "model" / "training.json"));
  // Per-family validation figures, the masks-alone turn among them.
  EXPECT_TRUE(report->epochs.back().per_family.contains("blocks-in-bowls"));
  EXPECT_TRUE(report->epochs.back().per_family["blocks-in-bowls"].contains("mask_overlap_rotation"));

  // Resume continues after the last epoch.
  TrainerOptions more = options;
  more.resume = true;
  more.epochs = 13;
  absl::StatusOr<TrainingReport> resumed = Train(samples, vocabulary, more);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  ASSERT_EQ(resumed->epochs.size(), 13u);
  EXPECT_EQ(resumed->epochs.back().epoch, 13);

  LearnedConfig config;
  config.model_path = report->model_path;
  absl::StatusOr<std::unique_ptr<LearnedGrounder>> grounder = LearnedGrounder::Create(config);
  ASSERT_TRUE(grounder.ok()) << grounder.status();
  absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(0);
  ASSERT_TRUE(episode.ok());
  GroundSubtaskRequest request;
  request.observation = *ObservationFromDecoded(episode->steps[0].observation, "observation");
  request.workspace = testing::DefaultCellWorkspace();
  request.subtask = episode->steps[0].subtask;
  absl::StatusOr<GroundingResult> result = (*grounder)->GroundSubtask(request);
  ASSERT_TRUE(result.ok()) << result.status();
  // Adaptive masks restrict the pick to the red block and the place to the red bowl.
  EXPECT_LT((result->pick.position_m.head<2>() - Eigen::Vector2d(0.22, 0.10)).norm(), 0.03);
  EXPECT_LT((result->place.position_m.head<2>() - Eigen::Vector2d(0.38, -0.25)).norm(), 0.07);
  EXPECT_NEAR(result->object_height_m, testing::kBlockSizeM, 0.01);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace exs2d::grounding::learned
