// The committed phrasing evaluation set runs in CI against the rules backend: at least 300 phrasings over the
// four families and every category, and every case not marked as a known gap gets its exact DAG or refusal.
// Also the loader's and the scorer's own behaviour.
#include "services/subtask_generator/eval/phrasing_set.h"

#include <cstdlib>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/subtask_generator/backends/backend_factory.h"

namespace exs2d::subtask {
namespace {

using ::testing::HasSubstr;

std::string SetPath() {
  const char* source = std::getenv("EXS2D_SOURCE_DIR");
  return std::string(source != nullptr ? source : ".") + "/services/subtask_generator/eval/phrasings/phrasings.jsonl";
}

std::unique_ptr<SubtaskBackend> Rules() {
  auto backend = CreateSubtaskBackend(SubtaskGeneratorConfig{});
  EXPECT_TRUE(backend.ok()) << backend.status();
  return *std::move(backend);
}

TEST(PhrasingSetTest, CommittedSetCoversEveryFamilyAndCategory) {
  const absl::StatusOr<std::vector<PhrasingCase>> cases = LoadPhrasingSet(SetPath());
  ASSERT_TRUE(cases.ok()) << cases.status();
  EXPECT_GE(cases->size(), 300u);
  std::set<std::string> families, categories;
  for (const PhrasingCase& phrasing_case : *cases) {
    families.insert(phrasing_case.family);
    categories.insert(phrasing_case.category);
  }
  EXPECT_EQ(families, (std::set<std::string>{"assemble-kit", "blocks-in-bowls", "stack-blocks-in-zone",
                                             "symmetric-letters"}));
  EXPECT_EQ(categories, (std::set<std::string>{"filler", "mismatches", "negation", "nonsense", "plain",
                                               "quantities", "relations", "sequencing", "synonyms"}));
}

TEST(PhrasingSetTest, RulesBackendGetsEveryCaseThatIsNoKnownGap) {
  const absl::StatusOr<std::vector<PhrasingCase>> cases = LoadPhrasingSet(SetPath());
  ASSERT_TRUE(cases.ok()) << cases.status();
  std::unique_ptr<SubtaskBackend> backend = Rules();
  const absl::StatusOr<PhrasingReport> report = EvaluatePhrasingSet(*backend, *cases);
  ASSERT_TRUE(report.ok()) << report.status();
  for (size_t i = 0; i < cases->size(); ++i) {
    if ((*cases)[i].known_gap.empty()) {
      EXPECT_TRUE(report->results[i].exact)
          << (*cases)[i].id << " \"" << (*cases)[i].instruction << "\": " << report->results[i].detail;
    }
  }
}

class PhrasingSetFileTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const std::string path = ::testing::TempDir() + "/phrasings_test.jsonl";
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(PhrasingSetFileTest, MalformedCasesNameTheLineAndField) {
  auto cases = LoadPhrasingSet(Write(
      "# comment\n\n{\"id\": \"a\", \"family\": \"blocks-in-bowls\", \"split\": \"eval\", \"seed\": 1, "
      "\"category\": \"plain\", \"instruction\": \"x\"}\n"));
  EXPECT_EQ(cases.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(cases.status().message(), HasSubstr(":3"));
  EXPECT_THAT(cases.status().message(), HasSubstr("subtasks"));
  cases = LoadPhrasingSet(Write("{\"id\": \"a\"}\n"));
  EXPECT_THAT(cases.status().message(), HasSubstr(".family"));
  cases = LoadPhrasingSet(Write("not json\n"));
  EXPECT_THAT(cases.status().message(), HasSubstr("not JSON"));
  EXPECT_EQ(LoadPhrasingSet("/nonexistent/phrasings.jsonl").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(PhrasingSetFileTest, ScoresPlansAndRefusals) {
  // blocks-in-bowls eval seed 1: read the scene, then score a right plan, a wrong one and refusals.
  PhrasingCase probe;
  probe.family = "blocks-in-bowls";
  probe.split = "eval";
  probe.seed = 1;
  const absl::StatusOr<domain::SceneDescription> scene = PhrasingScene(probe);
  ASSERT_TRUE(scene.ok()) << scene.status();
  std::string block, bowl;
  for (const domain::SceneObject& object : scene->objects) {
    if (object.category == domain::ObjectCategory::kBlock && block.empty()) block = object.id;
  }
  for (const domain::SceneObject& object : scene->objects) {
    if (object.category == domain::ObjectCategory::kBowl && block == "block_" + object.color) bowl = object.id;
  }
  ASSERT_FALSE(bowl.empty());
  const std::string color = bowl.substr(5);
  std::unique_ptr<SubtaskBackend> backend = Rules();

  PhrasingCase right = probe;
  right.instruction = "put the " + color + " block in the " + color + " bowl";
  right.subtasks = {{block, bowl, right.instruction}};
  CaseResult result = EvaluateCase(*backend, right, *scene);
  EXPECT_TRUE(result.exact) << result.detail;
  EXPECT_EQ(result.edits, 0);

  PhrasingCase wrong = right;
  wrong.subtasks = {{block, "bowl_elsewhere", "put the " + color + " block in the other bowl"}};
  result = EvaluateCase(*backend, wrong, *scene);
  EXPECT_FALSE(result.exact);
  EXPECT_GT(result.edits, 0);

  PhrasingCase refusal = probe;
  refusal.instruction = "put the heavy blocks in the bowls";
  refusal.refusal = true;
  refusal.refusal_code = absl::StatusCode::kInvalidArgument;
  refusal.refusal_names = "heavy";
  result = EvaluateCase(*backend, refusal, *scene);
  EXPECT_TRUE(result.exact) << result.detail;
  EXPECT_EQ(result.truth_tokens, 2);
  refusal.refusal_names = "light";
  result = EvaluateCase(*backend, refusal, *scene);
  EXPECT_FALSE(result.exact);
  EXPECT_EQ(result.edits, 1);
  refusal.instruction = right.instruction;
  result = EvaluateCase(*backend, refusal, *scene);
  EXPECT_EQ(result.edits, 2);
}

}  // namespace
}  // namespace exs2d::subtask
