// Training end to end on two recorded demonstrations (synthetic renders written with the demonstration
// writer and read back through the dataset reader): the loss falls, the model file loads, and the learned
// backend grounds with it; model.pt holds the best validation epoch (BetterValidation), model_last.pt the
// last.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

Observation Stamped(Observation o) {
  o.capture_time = absl::FromUnixSeconds(1700000000);
  return o;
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
  header.workspace = w;
  header.intrinsics = camera.intrinsics;
  header.camera_in_world = camera.camera_in_world;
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
    s.observation = Stamped(testing::RenderScene(scene.boxes(), camera));
    s.subtask = BlockToBowl(step == 0 ? "s1" : "s2", step == 0 ? "red" : "blue");
    const Eigen::Vector2d from = step == 0 ? l.red_block : l.blue_block;
    const Eigen::Vector2d to = step == 0 ? l.red_bowl : l.blue_bowl;
    s.pick.position_m = Eigen::Vector3d(from.x(), from.y(), block);
    s.place.position_m = Eigen::Vector3d(to.x(), to.y(), floor + block);
    RETURN_IF_ERROR(writer.AddStep(s));
  }
  return writer.EndEpisode();
}

// Two blocks-in-bowls episodes written to `dir`/demos, read back and turned into 4 samples.
struct PreparedSet {
  std::vector<TrainingSample> samples;
  SubtaskVocabulary vocabulary;
};

void Prepare(const std::filesystem::path& dir, PreparedSet& out) {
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
  out.vocabulary = SubtaskVocabulary::Build(subtasks);
  ASSERT_TRUE(AssignTokens(out.vocabulary, set.samples).ok());
  out.samples = set.samples;
}

TrainerOptions TinyOptions(const std::filesystem::path& out_dir, int epochs) {
  TrainerOptions options;
  options.out_dir = out_dir.string();
  options.epochs = epochs;
  options.batch_size = 4;
  options.learning_rate = 3e-3;
  options.max_rotation_rad = 0.0;
  options.max_shift_px = 0.0;
  options.threads = 2;
  options.shape.rotations = 8;
  options.shape.crop_px = 32;
  options.quiet = true;
  return options;
}

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

EpochRecord Record(int epoch, double all, double loss) {
  EpochRecord r;
  r.epoch = epoch;
  r.action_accuracy = all;
  r.validation_loss = loss;
  return r;
}

TEST(BetterValidationTest, MoreAllThreeRightWinsAndATieGoesToTheLowerValidationLoss) {
  EXPECT_TRUE(BetterValidation(Record(5, 0.78, 3.0), Record(8, 0.74, 2.7)));  // Accuracy beats loss.
  EXPECT_FALSE(BetterValidation(Record(8, 0.74, 2.7), Record(5, 0.78, 3.0)));
  EXPECT_TRUE(BetterValidation(Record(3, 0.5, 1.0), Record(2, 0.5, 1.5)));  // Tie: lower loss.
  EXPECT_FALSE(BetterValidation(Record(3, 0.5, 1.5), Record(2, 0.5, 1.0)));
  EXPECT_FALSE(BetterValidation(Record(3, 0.5, 1.0), Record(2, 0.5, 1.0)));  // Full tie: the earlier stays.
}

TEST(LearnedTrainingTest, ModelFileHoldsTheBestValidationEpochAndModelLastTheLast) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("exs2d_learned_selection_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  PreparedSet set;
  ASSERT_NO_FATAL_FAILURE(Prepare(dir, set));
  TrainerOptions options = TinyOptions(dir / "model", 3);
  // Large steps: in this run epoch 2 has all four samples right and epoch 3 a lower validation loss but
  // fewer right, so the best epoch is not the last.
  options.learning_rate = 1e-2;
  options.write_last = true;
  absl::StatusOr<TrainingReport> report = Train(set.samples, set.vocabulary, options);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->epochs.size(), 3u);
  ASSERT_EQ(report->last_model_path, (dir / "model" / "model_last.pt").string());

  // The selected epoch is the best of the recorded ones by the rule.
  const EpochRecord* best = &report->epochs.front();
  for (const EpochRecord& e : report->epochs) {
    if (BetterValidation(e, *best)) best = &e;
  }
  EXPECT_EQ(report->selected_epoch, best->epoch);
  ASSERT_NE(best->epoch, 3)
      << "this run's best epoch is its last: the test would not tell model.pt from model_last.pt";
  const nlohmann::json training = ReadJson(dir / "model" / "training.json");
  ASSERT_FALSE(training.is_discarded());
  EXPECT_EQ(training["selection"]["selected_epoch"], best->epoch);
  EXPECT_EQ(training["selection"]["last_epoch"], 3);
  EXPECT_EQ(training["validation"]["epoch"], best->epoch);
  absl::StatusOr<LoadedModel> loaded = LoadModel(report->model_path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->training["selection"]["selected_epoch"], best->epoch);

  // Evaluated again, model.pt gives the selected epoch's validation figures and model_last.pt the last's:
  // the files hold those epochs' weights.
  for (const auto& [path, expected] :
       {std::pair<std::string, const EpochRecord*>{report->model_path, best},
        std::pair<std::string, const EpochRecord*>{report->last_model_path, &report->epochs.back()}}) {
    TrainerOptions evaluate = TinyOptions(dir / "evaluate", 1);
    evaluate.evaluate_model = path;
    absl::StatusOr<TrainingReport> evaluated = Train(set.samples, set.vocabulary, evaluate);
    ASSERT_TRUE(evaluated.ok()) << evaluated.status();
    EXPECT_NEAR(evaluated->epochs.back().validation_loss, expected->validation_loss,
                1e-4 * expected->validation_loss)
        << path;
    EXPECT_DOUBLE_EQ(evaluated->epochs.back().action_accuracy, expected->action_accuracy) << path;
  }

  // Resumed for one more epoch, the selection still knows the best epoch of the first run.
  TrainerOptions more = options;
  more.resume = true;
  more.epochs = 4;
  absl::StatusOr<TrainingReport> resumed = Train(set.samples, set.vocabulary, more);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  ASSERT_EQ(resumed->epochs.size(), 4u);
  const EpochRecord& fourth = resumed->epochs.back();
  EXPECT_EQ(resumed->selected_epoch, BetterValidation(fourth, *best) ? 4 : best->epoch);
  std::filesystem::remove_all(dir);
}

TEST(LearnedTrainingTest, TwoDemonstrationsTrainAModelThatLoadsAndGrounds) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("exs2d_learned_training_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  PreparedSet set;
  ASSERT_NO_FATAL_FAILURE(Prepare(dir, set));
  const SubtaskVocabulary& vocabulary = set.vocabulary;
  absl::StatusOr<demos::DemoDataset> dataset = demos::DemoDataset::Open((dir / "demos").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status();

  const TrainerOptions options = TinyOptions(dir / "model", 12);
  const std::vector<TrainingSample>& samples = set.samples;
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
