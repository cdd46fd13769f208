// The learned model file: a round trip gives the same outputs; a missing, truncated, foreign or
// wrong-shaped file is a clear INVALID_ARGUMENT naming the file and the tensor, never a crash.
#include "services/grounding/backends/learned/model_file.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/grounding/backends/learned/learned_grounder.h"

namespace exs2d::grounding::learned {
namespace {

using ::testing::HasSubstr;

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("exs2d_model_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    vocabulary_ = *SubtaskVocabulary::FromTokens({"pick.category=block", "target.category=bowl"});
    shape_.vocabulary_size = vocabulary_.size();
    shape_.rotations = 8;
    shape_.crop_px = 16;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
  SubtaskVocabulary vocabulary_;
  NetworkShape shape_;
};

TEST_F(ModelFileTest, RoundTripKeepsWeightsVocabularyAndTrainingRecord) {
  torch::manual_seed(3);
  GroundingNetwork network(shape_);
  ASSERT_TRUE(SaveModel(Path("m.pt"), network, vocabulary_, {{"seed", 3}}).ok());
  absl::StatusOr<LoadedModel> loaded = LoadModel(Path("m.pt"));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->vocabulary.tokens(), vocabulary_.tokens());
  EXPECT_EQ(loaded->training.value("seed", 0), 3);
  EXPECT_EQ(loaded->network->shape().rotations, 8);
  torch::NoGradGuard no_grad;
  network->eval();
  torch::Tensor x = torch::rand({1, kPickInputChannels, 32, 16});
  torch::Tensor tokens = torch::tensor({1L, 2L}).view({1, 2});
  torch::Tensor a = network->pick->forward(x, network->Embed(tokens));
  torch::Tensor b = loaded->network->pick->forward(x, loaded->network->Embed(tokens));
  EXPECT_TRUE(torch::equal(a, b));
}

TEST_F(ModelFileTest, RotationGuidanceIsKeptAndAnUnguidedFileLoadsWithout) {
  shape_.rotation_guidance = true;
  GroundingNetwork guided(shape_);
  ASSERT_TRUE(SaveModel(Path("guided.pt"), guided, vocabulary_, {}).ok());
  absl::StatusOr<LoadedModel> loaded = LoadModel(Path("guided.pt"));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE(loaded->network->shape().rotation_guidance);
  shape_.rotation_guidance = false;
  GroundingNetwork plain(shape_);
  ASSERT_TRUE(SaveModel(Path("plain.pt"), plain, vocabulary_, {}).ok());
  loaded = LoadModel(Path("plain.pt"));
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_FALSE(loaded->network->shape().rotation_guidance);
}

TEST_F(ModelFileTest, MissingFileIsNamed) {
  absl::StatusOr<LoadedModel> loaded = LoadModel(Path("nowhere.pt"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(loaded.status().message(), HasSubstr("nowhere.pt"));
}

TEST_F(ModelFileTest, TruncatedAndForeignFilesAreRefused) {
  GroundingNetwork network(shape_);
  ASSERT_TRUE(SaveModel(Path("m.pt"), network, vocabulary_, {}).ok());
  const auto size = std::filesystem::file_size(Path("m.pt"));
  std::filesystem::copy_file(Path("m.pt"), Path("cut.pt"));
  std::filesystem::resize_file(Path("cut.pt"), size / 2);
  absl::StatusOr<LoadedModel> cut = LoadModel(Path("cut.pt"));
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(cut.status().message(), HasSubstr("cut.pt"));
  std::ofstream(Path("text.pt")) << "not a model";
  absl::StatusOr<LoadedModel> text = LoadModel(Path("text.pt"));
  ASSERT_FALSE(text.ok());
  EXPECT_THAT(text.status().message(), HasSubstr("not a readable model archive"));
}

TEST_F(ModelFileTest, WrongShapedTensorIsNamedWithBothShapes) {
  // A file whose metadata claims the default shape but whose tensors come from a wider network.
  NetworkShape wide = shape_;
  wide.channels[0] = 20;
  GroundingNetwork wrong(wide);
  ASSERT_TRUE(SaveModel(Path("wide.pt"), wrong, vocabulary_, {}).ok());
  torch::serialize::InputArchive in;
  in.load_from(Path("wide.pt"));
  c10::IValue metadata;
  ASSERT_TRUE(in.try_read("exs2d.metadata", metadata));
  nlohmann::json json = nlohmann::json::parse(metadata.toStringRef());
  json["network"]["channels"][0] = 16;
  torch::serialize::OutputArchive out;
  out.write("exs2d.metadata", c10::IValue(json.dump()));
  for (const auto& item : wrong->named_parameters()) out.write(item.key(), item.value());
  out.save_to(Path("claims.pt"));
  absl::StatusOr<LoadedModel> loaded = LoadModel(Path("claims.pt"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(loaded.status().message(), HasSubstr("pick.enc1.0.weight"));
  EXPECT_THAT(loaded.status().message(), HasSubstr("[20, 5, 3, 3]"));
  EXPECT_THAT(loaded.status().message(), HasSubstr("[16, 5, 3, 3]"));
}

TEST_F(ModelFileTest, MissingTensorIsNamed) {
  GroundingNetwork network(shape_);
  ASSERT_TRUE(SaveModel(Path("m.pt"), network, vocabulary_, {}).ok());
  torch::serialize::InputArchive in;
  in.load_from(Path("m.pt"));
  c10::IValue metadata;
  ASSERT_TRUE(in.try_read("exs2d.metadata", metadata));
  torch::serialize::OutputArchive out;
  out.write("exs2d.metadata", metadata);
  for (const auto& item : network->named_parameters()) {
    if (item.key() != "rotation.film.bias") out.write(item.key(), item.value());
  }
  out.save_to(Path("holes.pt"));
  absl::StatusOr<LoadedModel> loaded = LoadModel(Path("holes.pt"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.status().message(), HasSubstr("rotation.film.bias missing"));
}

TEST_F(ModelFileTest, GrounderStartUpReportsABadModelFile) {
  std::ofstream(Path("bad.pt")) << "garbage";
  LearnedConfig config;
  config.model_path = Path("bad.pt");
  absl::StatusOr<std::unique_ptr<LearnedGrounder>> grounder = LearnedGrounder::Create(config);
  ASSERT_FALSE(grounder.ok());
  EXPECT_EQ(grounder.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(grounder.status().message(), HasSubstr("bad.pt"));
}

}  // namespace
}  // namespace exs2d::grounding::learned
