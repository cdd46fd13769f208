// The contract of subtask_backend.h, run against every backend: "rules" directly and "vlm" against the fake
// OpenAI-compatible server playing a perfect model (it answers with what the rules backend plans, so the
// suite tests the vlm plumbing on the same cases).
#include <functional>
#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "services/subtask_generator/backends/rules/test/scenes.h"
#include "services/subtask_generator/backends/vlm/test/fake_openai_server.h"
#include "services/subtask_generator/backends/vlm/vlm_backend.h"
#include "services/subtask_generator/plan_validator.h"

namespace exs2d::subtask {
namespace {

using ::testing::IsEmpty;
using ::testing::Not;
using nlohmann::json;

struct Case {
  std::function<domain::SceneDescription()> scene;
  std::string instruction;
};

std::vector<Case> Cases() {
  return {{testing::StackScene, "stack all the blocks on the green zone"},
          {testing::BowlScene, "put the blocks in the bowls with matching colours"},
          {testing::LetterScene, "put the letters with a horizontal axis of symmetry in the blue zone"},
          {testing::KitScene, "assemble the kit"},
          {testing::KitScene, "put the red E in the left E hole"}};
}

// A perfect model: plans with the rules backend, orders by placement precedence, captions trivially.
class PerfectModel {
 public:
  PerfectModel() : rules_(*RulesBackend::Create(RulesBackendConfig{})) {}

  void SetScene(domain::SceneDescription scene) {
    absl::MutexLock lock(&mu_);
    scene_ = std::move(scene);
  }

  testing::FakeHttpResponse Answer(const testing::FakeHttpRequest& request) {
    const json body = json::parse(request.body, nullptr, false);
    std::string answer = "A tidy table.";
    if (body.is_object() && body.contains("response_format")) {
      const std::string name = body["response_format"]["json_schema"]["name"];
      const json& content = body["messages"][1]["content"];
      const std::string text = content.is_array() ? content[0]["text"].get<std::string>() : content.get<std::string>();
      answer = name == "subtask_plan" ? Plan(text) : Precedence(text);
    }
    return {200, {}, testing::FakeOpenAiServer::CompletionBody(answer), false};
  }

 private:
  std::string Plan(const std::string& prompt) {
    std::string instruction;
    for (absl::string_view line : absl::StrSplit(prompt, '\n')) {
      if (absl::ConsumePrefix(&line, "Instruction: ")) instruction = std::string(line);
    }
    absl::MutexLock lock(&mu_);
    auto plan = rules_->GenerateSubtasks(EncodedImage{}, scene_, instruction, absl::InfiniteFuture());
    json subtasks = json::array();
    if (plan.ok()) {
      for (const domain::Subtask& subtask : plan->subtasks) {
        subtasks.push_back({{"id", subtask.id},
                            {"text", subtask.text},
                            {"pick", subtask.pick.object_id},
                            {"target", subtask.target.object_id},
                            {"predecessors", subtask.predecessors}});
      }
    }
    return json{{"subtasks", subtasks}}.dump();
  }

  static std::string Precedence(const std::string& prompt) {
    std::map<std::string, std::string> mover;  // object -> subtask id
    std::vector<json> lines;
    for (absl::string_view line : absl::StrSplit(prompt, '\n')) {
      const json item = json::parse(line.begin(), line.end(), nullptr, false);
      if (item.is_object() && item.contains("pick")) {
        lines.push_back(item);
        mover[item["pick"]] = item["id"];
      }
    }
    json subtasks = json::array();
    for (const json& item : lines) {
      std::vector<std::string> predecessors;
      if (auto found = mover.find(item["target"]); found != mover.end()) predecessors.push_back(found->second);
      subtasks.push_back({{"id", item["id"]}, {"predecessors", predecessors}});
    }
    return json{{"subtasks", subtasks}}.dump();
  }

  std::unique_ptr<RulesBackend> rules_;
  absl::Mutex mu_;
  domain::SceneDescription scene_ ABSL_GUARDED_BY(mu_);
};

class SubtaskBackendConformanceTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "rules") {
      backend_ = *RulesBackend::Create(RulesBackendConfig{});
      return;
    }
    auto server = testing::FakeOpenAiServer::Start(
        [this](const testing::FakeHttpRequest& request) { return model_.Answer(request); });
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    VlmBackendConfig config;
    config.base_url = server_->base_url();
    const char* root = std::getenv("EXS2D_SOURCE_DIR");
    config.prompt_dir = std::string(root != nullptr ? root : ".") + "/services/subtask_generator/prompts";
    auto backend = VlmBackend::Create(config);
    ASSERT_TRUE(backend.ok()) << backend.status();
    backend_ = *std::move(backend);
  }

  domain::SceneDescription Use(domain::SceneDescription scene) {
    model_.SetScene(scene);
    return scene;
  }

  PerfectModel model_;
  std::unique_ptr<testing::FakeOpenAiServer> server_;
  std::unique_ptr<SubtaskBackend> backend_;
};

TEST_P(SubtaskBackendConformanceTest, PlansAreValidDagsOverSceneObjects) {
  EXPECT_EQ(backend_->Name(), GetParam());
  for (const Case& c : Cases()) {
    const domain::SceneDescription scene = Use(c.scene());
    const auto plan = backend_->GenerateSubtasks(EncodedImage{}, scene, c.instruction, absl::Now() + absl::Seconds(30));
    ASSERT_TRUE(plan.ok()) << c.instruction << ": " << plan.status();
    EXPECT_EQ(plan->backend, GetParam());
    EXPECT_THAT(plan->fallback_reason, IsEmpty());
    EXPECT_TRUE(ValidatePlan(plan->subtasks, scene).ok()) << c.instruction;
    for (const domain::Subtask& subtask : plan->subtasks) {
      EXPECT_NE(subtask.pick.category, domain::ObjectCategory::kUnknown);
      EXPECT_THAT(subtask.pick.description, Not(IsEmpty()));
      EXPECT_THAT(subtask.target.description, Not(IsEmpty()));
    }
  }
}

TEST_P(SubtaskBackendConformanceTest, BadRequestsAreInvalidArgument) {
  const domain::SceneDescription scene = Use(testing::StackScene());
  EXPECT_EQ(backend_->GenerateSubtasks(EncodedImage{}, scene, "", absl::Now() + absl::Seconds(5)).status().code(),
            absl::StatusCode::kInvalidArgument);
  domain::SceneDescription duplicate = scene;
  duplicate.objects[1].id = duplicate.objects[0].id;
  EXPECT_EQ(backend_->GenerateSubtasks(EncodedImage{}, duplicate, "stack the blocks", absl::Now() + absl::Seconds(5))
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(backend_->GenerateSubtasks(EncodedImage{}, domain::SceneDescription{}, "stack the blocks",
                                       absl::Now() + absl::Seconds(5))
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_P(SubtaskBackendConformanceTest, ExpiredDeadlineIsDeadlineExceeded) {
  const domain::SceneDescription scene = Use(testing::StackScene());
  EXPECT_EQ(backend_->GenerateSubtasks(EncodedImage{}, scene, "stack the blocks on the green zone", absl::Now())
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
}

TEST_P(SubtaskBackendConformanceTest, ACallerAlreadyGoneIsCancelledOnEveryMethod) {
  const domain::SceneDescription scene = Use(testing::StackScene());
  const CallBounds gone(absl::Now() + absl::Seconds(5), [] { return true; });
  EXPECT_EQ(backend_->GenerateSubtasks(EncodedImage{}, scene, "stack the blocks on the green zone", gone)
                .status()
                .code(),
            absl::StatusCode::kCancelled);
  EXPECT_EQ(backend_->DescribeScene(EncodedImage{}, scene, gone).status().code(),
            absl::StatusCode::kCancelled);
  absl::StatusOr<SubtaskPlan> plan = backend_->GenerateSubtasks(
      EncodedImage{}, scene, "stack the blocks on the green zone", absl::Now() + absl::Seconds(5));
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(backend_->InferPrecedence(plan->subtasks, EncodedImage{}, scene, gone).status().code(),
            absl::StatusCode::kCancelled);
}

TEST_P(SubtaskBackendConformanceTest, InferPrecedenceRestoresTheChain) {
  const domain::SceneDescription scene = Use(testing::StackScene());
  auto rules = *RulesBackend::Create(RulesBackendConfig{});
  auto plan = rules->GenerateSubtasks(EncodedImage{}, scene, "stack the blocks on the green zone", absl::InfiniteFuture());
  ASSERT_TRUE(plan.ok()) << plan.status();
  std::vector<domain::Subtask> subtasks = plan->subtasks;
  for (domain::Subtask& subtask : subtasks) subtask.predecessors.clear();
  const auto ordered = backend_->InferPrecedence(subtasks, EncodedImage{}, scene, absl::Now() + absl::Seconds(30));
  ASSERT_TRUE(ordered.ok()) << ordered.status();
  ASSERT_EQ(ordered->subtasks.size(), plan->subtasks.size());
  for (size_t i = 0; i < subtasks.size(); ++i) {
    EXPECT_EQ(ordered->subtasks[i].id, plan->subtasks[i].id);
    EXPECT_EQ(ordered->subtasks[i].predecessors, plan->subtasks[i].predecessors);
  }
}

TEST_P(SubtaskBackendConformanceTest, DescribeSceneGivesACaption) {
  const domain::SceneDescription scene = Use(testing::BowlScene());
  const auto caption = backend_->DescribeScene(EncodedImage{}, scene, absl::Now() + absl::Seconds(30));
  ASSERT_TRUE(caption.ok()) << caption.status();
  EXPECT_THAT(caption->text, Not(IsEmpty()));
  EXPECT_EQ(caption->backend, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Backends, SubtaskBackendConformanceTest, ::testing::Values("rules", "vlm"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace exs2d::subtask
