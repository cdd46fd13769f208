// Kinesthetic demonstrations train the learned agent: the recorder, driven as a lab drives it (a fake Pro 630
// controller moved "by hand" in free-drive, the replay camera playing a recorded session of the table),
// writes a dataset that the learned agent's own training reads into samples and trains a model on, and the
// model loads for serving. One dataset format for both ends, checked end to end.
#include <unistd.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/demos/demo_dataset.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/camera/replay_camera.h"
#include "services/arm_gateway/camera/session_folder.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/backends/learned/training/trainer.h"
#include "services/grounding/backends/learned/training/training_set.h"
#include "services/grounding/test/synthetic_renderer.h"
#include "services/grounding/test/synthetic_scene.h"
#include "tools/kinesthetic/kinesthetic_recorder.h"

namespace exs2d::kinesthetic {
namespace {

namespace fake = arm_gateway::elephant::testing;
namespace learned = grounding::learned;

constexpr double kDeg = M_PI / 180.0;

// A stand-in FK that makes "moving the arm by hand to a point" easy to write: the tool sits at (q1, q2, q3)
// meters in the base, pointing along the base x axis turned by q4.
Eigen::Isometry3d ToolInBase(const Eigen::VectorXd& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(q[3], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(q[0], q[1], q[2]);
  return pose;
}

// The joint angles (deg) that put the tool of ToolInBase at `point`.
fake::Joints6Deg HandAt(const Eigen::Vector3d& point) {
  return {point.x() / kDeg, point.y() / kDeg, point.z() / kDeg, 0.0, 0.0, 0.0};
}

struct Layout {
  Eigen::Vector2d red_block, red_bowl, blue_block, blue_bowl;
};

TEST(KinestheticTrainingTest, RecordedDemonstrationsTrainAModelThatLoads) {
  const std::filesystem::path root =
      std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_kinesthetic_training_", getpid());
  std::filesystem::remove_all(root);
  const grounding::testing::CameraSetup camera = grounding::testing::DefaultCellCamera();
  const std::vector<Layout> layouts = {{{0.22, 0.10}, {0.38, -0.25}, {0.30, -0.05}, {0.40, 0.28}},
                                       {{0.35, -0.30}, {0.25, 0.05}, {0.25, 0.30}, {0.38, -0.10}}};
  // The session the replay camera plays: one frame of the table per demonstration.
  {
    auto session = arm_gateway::camera::SessionWriter::Create((root / "session").string());
    ASSERT_TRUE(session.ok()) << session.status();
    for (const Layout& l : layouts) {
      grounding::testing::SyntheticScene scene;
      scene.AddBowl("red", l.red_bowl.x(), l.red_bowl.y()).AddBowl("blue", l.blue_bowl.x(), l.blue_bowl.y());
      scene.AddBlock("red", l.red_block.x(), l.red_block.y(), 0.0)
          .AddBlock("blue", l.blue_block.x(), l.blue_block.y(), 0.0);
      ASSERT_TRUE((*session)->Append(grounding::testing::RenderScene(scene.boxes(), camera)).ok());
    }
  }
  arm_gateway::CameraModel model{camera.intrinsics, camera.camera_in_world};
  auto replay = arm_gateway::camera::ReplayCamera::Create((root / "session").string(), false, model);
  ASSERT_TRUE(replay.ok()) << replay.status();
  auto controller = fake::FakePro630Controller::Create();
  ASSERT_TRUE(controller.ok()) << controller.status();
  arm_gateway::elephant::Pro630ClientOptions client_options;
  client_options.host = "127.0.0.1";
  client_options.port = (*controller)->port();
  auto client = arm_gateway::elephant::Pro630Client::Create(client_options);
  ASSERT_TRUE(client.ok()) << client.status();

  demos::DatasetInfo info;
  info.source = demos::DemoSource::kKinesthetic;
  info.families = {"blocks-in-bowls"};
  info.created_by = "kinesthetic_training_test";
  auto writer = demos::DemoWriter::Create((root / "dataset").string(), info);
  ASSERT_TRUE(writer.ok()) << writer.status();
  KinestheticRecorderOptions options;
  options.cell_id = "pro630_lab";
  options.tool_pose_in_base = ToolInBase;
  options.workspace = grounding::testing::DefaultCellWorkspace();
  auto recorder = KinestheticRecorder::Create(options, client->get(), replay->get(), writer->get());
  ASSERT_TRUE(recorder.ok()) << recorder.status();
  const domain::ObjectRef block{"", domain::ObjectCategory::kBlock, "red", "", "red block"};
  const domain::ObjectRef bowl{"", domain::ObjectCategory::kBowl, "red", "", "red bowl"};
  const double block_m = grounding::testing::kBlockSizeM;
  for (size_t i = 0; i < layouts.size(); ++i) {
    const Layout& l = layouts[i];
    ASSERT_TRUE(
        (*recorder)
            ->BeginEpisode(absl::StrCat("kin_", i), "blocks-in-bowls", "put the red block in the red bowl")
            .ok());
    ASSERT_TRUE((*controller)->MoveByHand(HandAt({l.red_block.x(), l.red_block.y(), block_m})).ok());
    ASSERT_TRUE((*recorder)->MarkPick(block, "put the red block in the red bowl").ok());
    ASSERT_TRUE(
        (*controller)
            ->MoveByHand(HandAt({l.red_bowl.x(), l.red_bowl.y(), grounding::testing::kBowlFloorM + block_m}))
            .ok());
    ASSERT_TRUE((*recorder)->MarkPlace(bowl).ok());
    ASSERT_TRUE((*recorder)->EndEpisode().ok());
  }
  ASSERT_TRUE((*writer)->Close().ok());

  // The learned agent's training reads it as it reads the simulator's demonstrations.
  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open((root / "dataset").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  absl::StatusOr<std::unique_ptr<grounding::ClassicalGrounder>> detection =
      grounding::ClassicalGrounder::Create();
  ASSERT_TRUE(detection.ok()) << detection.status();
  learned::TrainingSetOptions set_options;
  set_options.rotations = 8;
  learned::TrainingSet set;
  const absl::Status read = learned::AppendTrainingSet(*dataset, **detection, set_options, set);
  ASSERT_TRUE(read.ok()) << read;
  ASSERT_EQ(set.samples.size(), layouts.size());
  EXPECT_TRUE(set.skipped.empty()) << set.skipped.begin()->first;
  EXPECT_EQ(set.samples_per_family["blocks-in-bowls"], 2);
  for (size_t i = 0; i < layouts.size(); ++i) {
    const learned::TrainingSample& s = set.samples[i];
    EXPECT_EQ(s.subtask.pick.color, "red");
    EXPECT_EQ(s.rotation_bin, 0) << "the hand did not turn the tool";
  }
  std::vector<domain::Subtask> subtasks;
  for (const learned::TrainingSample& s : set.samples) subtasks.push_back(s.subtask);
  const learned::SubtaskVocabulary vocabulary = learned::SubtaskVocabulary::Build(subtasks);
  ASSERT_TRUE(learned::AssignTokens(vocabulary, set.samples).ok());

  learned::TrainerOptions trainer;
  trainer.out_dir = (root / "model").string();
  trainer.epochs = 2;
  trainer.batch_size = 2;
  trainer.max_rotation_rad = 0.0;
  trainer.max_shift_px = 0.0;
  trainer.threads = 2;
  trainer.shape.rotations = 8;
  trainer.shape.crop_px = 32;
  trainer.quiet = true;
  absl::StatusOr<learned::TrainingReport> report = learned::Train(set.samples, vocabulary, trainer);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->epochs.size(), 2u);
  EXPECT_EQ(report->train_samples, 2);
  grounding::learned::LearnedConfig config;
  config.model_path = report->model_path;
  absl::StatusOr<std::unique_ptr<learned::LearnedGrounder>> grounder =
      learned::LearnedGrounder::Create(config);
  EXPECT_TRUE(grounder.ok()) << grounder.status();
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace exs2d::kinesthetic
