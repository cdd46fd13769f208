#include "services/subtask_generator/backends/vlm/vlm_backend.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <deque>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/synchronization/mutex.h"
#include "common/image/image_codec.h"
#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "services/subtask_generator/backends/rules/test/scenes.h"
#include "services/subtask_generator/backends/vlm/chat_completion_client.h"
#include "services/subtask_generator/backends/vlm/test/fake_openai_server.h"

namespace exs2d::subtask {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using nlohmann::json;
using testing::FakeHttpRequest;
using testing::FakeHttpResponse;
using testing::FakeOpenAiServer;

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr char kModel[] = "test-model";

std::string PromptDir() {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return std::string(root != nullptr ? root : ".") + "/services/subtask_generator/prompts";
}

EncodedImage Observation(ImageEncoding encoding = ImageEncoding::kRawRgb8) {
  cv::Mat rgb(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 255);
  auto image = EncodeColorImage(rgb, encoding, 90);
  EXPECT_TRUE(image.ok()) << image.status();
  return *image;
}

std::string PlanJson(const std::vector<std::array<std::string, 3>>& rows,
                     const std::vector<std::vector<std::string>>& predecessors = {}) {
  json subtasks = json::array();
  for (size_t i = 0; i < rows.size(); ++i) {
    subtasks.push_back({{"id", rows[i][0]},
                        {"text", "put the thing there"},
                        {"pick", rows[i][1]},
                        {"target", rows[i][2]},
                        {"predecessors", i < predecessors.size() ? predecessors[i] : std::vector<std::string>{}}});
  }
  return json{{"subtasks", subtasks}}.dump();
}

const std::string& GoodPlan() {
  static const std::string* const kPlan = new std::string(PlanJson(
      {{"s1", "block_red", "bowl_red"}, {"s2", "block_blue", "bowl_blue"}, {"s3", "block_gray", "bowl_gray"}}));
  return *kPlan;
}

FakeHttpResponse Ok(std::string content, std::string finish_reason = "stop", std::string reasoning = "") {
  return {200, {}, FakeOpenAiServer::CompletionBody(content, finish_reason, reasoning), false};
}

// Checks every request against the contract and answers from a script.
class VlmBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto server = FakeOpenAiServer::Start([this](const FakeHttpRequest& request) { return Handle(request); });
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    config_.base_url = server_->base_url();
    config_.model = kModel;
    config_.prompt_dir = PromptDir();
    config_.api_key_env = "EXS2D_SUBGEN_TEST_KEY";
    config_.request_timeout_s = 5.0;
    config_.initial_backoff_s = 0.5;
    ::setenv("EXS2D_SUBGEN_TEST_KEY", "secret-key", 1);
  }

  void Script(std::vector<FakeHttpResponse> responses) {
    absl::MutexLock lock(&mu_);
    script_.assign(responses.begin(), responses.end());
  }

  std::unique_ptr<VlmBackend> Backend(bool fallback = false) {
    std::unique_ptr<SubtaskBackend> rules;
    if (fallback) rules = *RulesBackend::Create(RulesBackendConfig{});
    auto backend = VlmBackend::Create(config_, std::move(rules), [this](absl::Duration wait) {
      absl::MutexLock lock(&mu_);
      sleeps_.push_back(wait);
    });
    EXPECT_TRUE(backend.ok()) << backend.status();
    return *std::move(backend);
  }

  absl::StatusOr<SubtaskPlan> Generate(bool fallback = false, absl::Duration timeout = absl::Seconds(30)) {
    return Backend(fallback)->GenerateSubtasks(Observation(), testing::BowlScene(),
                                               "put the blocks in the bowls with matching colours",
                                               absl::Now() + timeout);
  }

  std::vector<json> Bodies() const {
    std::vector<json> bodies;
    for (const FakeHttpRequest& request : server_->requests()) bodies.push_back(json::parse(request.body));
    return bodies;
  }

  std::vector<absl::Duration> Sleeps() {
    absl::MutexLock lock(&mu_);
    return sleeps_;
  }

  FakeHttpResponse Handle(const FakeHttpRequest& request) {
    EXPECT_EQ(request.method, "POST");
    EXPECT_EQ(request.path, "/v1/chat/completions");
    EXPECT_EQ(request.headers.count("authorization") ? request.headers.at("authorization") : "",
              "Bearer secret-key");
    const json body = json::parse(request.body, nullptr, false);
    EXPECT_TRUE(body.is_object()) << request.body.substr(0, 200);
    if (body.is_object()) CheckBody(body);
    absl::MutexLock lock(&mu_);
    if (script_.empty()) return {500, {}, R"({"error": {"message": "script exhausted"}})", false};
    FakeHttpResponse response = script_.front();
    script_.pop_front();
    return response;
  }

  void CheckBody(const json& body) {
    EXPECT_EQ(body.value("model", ""), kModel);
    EXPECT_EQ(body.value("temperature", -1.0), 0.0);
    const json& messages = body["messages"];
    ASSERT_TRUE(messages.is_array());
    ASSERT_GE(messages.size(), 2u);
    EXPECT_EQ(messages[0]["role"], "system");
    EXPECT_EQ(messages[1]["role"], "user");
    for (size_t i = 2; i < messages.size(); ++i) EXPECT_EQ(messages[i]["role"], i % 2 == 0 ? "assistant" : "user");
    const json& content = messages[1]["content"];
    ASSERT_TRUE(content.is_array()) << "the user message carries text and the image";
    ASSERT_EQ(content.size(), 2u);
    EXPECT_EQ(content[0]["type"], "text");
    EXPECT_EQ(content[1]["type"], "image_url");
    const std::string url = content[1]["image_url"]["url"];
    const std::string prefix = "data:image/jpeg;base64,";
    ASSERT_TRUE(absl::StartsWith(url, prefix));
    std::string jpeg;
    ASSERT_TRUE(absl::Base64Unescape(url.substr(prefix.size()), &jpeg));
    const cv::Mat decoded = cv::imdecode(cv::Mat(1, static_cast<int>(jpeg.size()), CV_8UC1, jpeg.data()), cv::IMREAD_COLOR);
    EXPECT_EQ(decoded.cols, kWidth);
    EXPECT_EQ(decoded.rows, kHeight);
    if (body.contains("response_format")) {
      EXPECT_EQ(body["response_format"]["type"], "json_schema");
      EXPECT_TRUE(body["response_format"]["json_schema"]["schema"].is_object());
      EXPECT_TRUE(body["response_format"]["json_schema"].contains("name"));
    } else {
      EXPECT_TRUE(absl::StrContains(messages[0]["content"].get<std::string>(), "describe"))
          << "only captions go without a schema";
    }
  }

  std::unique_ptr<FakeOpenAiServer> server_;
  VlmBackendConfig config_;
  absl::Mutex mu_;
  std::deque<FakeHttpResponse> script_ ABSL_GUARDED_BY(mu_);
  std::vector<absl::Duration> sleeps_ ABSL_GUARDED_BY(mu_);
};

void ExpectGoodPlan(const absl::StatusOr<SubtaskPlan>& plan) {
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->backend, "vlm");
  EXPECT_THAT(plan->fallback_reason, IsEmpty());
  ASSERT_EQ(plan->subtasks.size(), 3u);
  EXPECT_EQ(plan->subtasks[0].pick.object_id, "block_red");
  EXPECT_EQ(plan->subtasks[0].pick.color, "red");
  EXPECT_EQ(plan->subtasks[0].pick.category, domain::ObjectCategory::kBlock);
  EXPECT_EQ(plan->subtasks[0].target.description, "red bowl");
}

TEST_F(VlmBackendTest, CleanJson) {
  Script({Ok(GoodPlan())});
  const auto plan = Generate();
  ExpectGoodPlan(plan);
  EXPECT_EQ(plan->raw_model_text, GoodPlan());
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 1u);
  const json& schema = bodies[0]["response_format"]["json_schema"]["schema"];
  const json& pick_enum = schema["properties"]["subtasks"]["items"]["properties"]["pick"]["enum"];
  EXPECT_NE(std::find(pick_enum.begin(), pick_enum.end(), "bowl_green"), pick_enum.end());
  const std::string user_text = bodies[0]["messages"][1]["content"][0]["text"];
  EXPECT_THAT(user_text, HasSubstr("put the blocks in the bowls with matching colours"));
  EXPECT_THAT(user_text, HasSubstr("\"id\":\"block_purple\""));
}

TEST_F(VlmBackendTest, JpegObservationPassesThrough) {
  Script({Ok(GoodPlan())});
  ExpectGoodPlan(Backend()->GenerateSubtasks(Observation(ImageEncoding::kJpeg), testing::BowlScene(),
                                             "put the blocks in the bowls", absl::Now() + absl::Seconds(30)));
}

TEST_F(VlmBackendTest, PngObservationIsSentAsJpeg) {
  Script({Ok(GoodPlan())});
  ExpectGoodPlan(Backend()->GenerateSubtasks(Observation(ImageEncoding::kPng), testing::BowlScene(),
                                             "put the blocks in the bowls", absl::Now() + absl::Seconds(30)));
}

TEST_F(VlmBackendTest, FencedJson) {
  Script({Ok("Here is the plan:\n```json\n" + GoodPlan() + "\n```\nLet me know.")});
  ExpectGoodPlan(Generate());
}

TEST_F(VlmBackendTest, ReasoningThenJson) {
  Script({Ok("<think>The red block {maybe} goes to the red bowl first.</think>\n\n" + GoodPlan())});
  ExpectGoodPlan(Generate());
}

TEST_F(VlmBackendTest, ReasoningWithoutOpeningTagAndReasoningField) {
  Script({Ok("Blocks match bowls by colour.\n</think>\n" + GoodPlan(), "stop", "separate reasoning")});
  ExpectGoodPlan(Generate());
}

TEST_F(VlmBackendTest, TruncatedAnswerIsRepaired) {
  Script({Ok(GoodPlan().substr(0, 40), "length"), Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 2u);
  const json& messages = bodies[1]["messages"];
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[2]["content"], GoodPlan().substr(0, 40));
  EXPECT_THAT(messages[3]["content"].get<std::string>(), HasSubstr("cut off"));
}

TEST_F(VlmBackendTest, TruncatedTwiceIsFailedPrecondition) {
  Script({Ok("{\"subtasks\": [", "length"), Ok("{\"subtasks\": [", "length")});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("finish_reason"));
}

TEST_F(VlmBackendTest, TooManyRequestsHonoursRetryAfter) {
  Script({{429, {{"Retry-After", "2"}}, R"({"error": {"message": "slow down", "code": 429}})", false}, Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
  EXPECT_THAT(Sleeps(), ElementsAre(absl::Seconds(2)));
  EXPECT_EQ(server_->requests().size(), 2u);
}

TEST_F(VlmBackendTest, ServerErrorIsRetriedWithBackoff) {
  Script({{500, {}, R"({"object": "error", "message": "engine died", "code": 500})", false},
          {503, {}, "", false},
          Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
  EXPECT_THAT(Sleeps(), ElementsAre(absl::Milliseconds(500), absl::Seconds(1)));
}

TEST_F(VlmBackendTest, AttemptsRunOutIsUnavailable) {
  Script({{500, {}, "", false}, {502, {}, "", false}, {503, {}, R"({"error": {"message": "overloaded"}})", false}});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(plan.status().message(), HasSubstr("overloaded"));
  EXPECT_EQ(server_->requests().size(), 3u);
}

TEST_F(VlmBackendTest, OtherClientErrorsAreNeverRetried) {
  Script({{404, {}, R"({"object": "error", "message": "The model `x` does not exist.", "code": 404})", false},
          Ok(GoodPlan())});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("does not exist"));
  EXPECT_EQ(server_->requests().size(), 1u);
  EXPECT_THAT(Sleeps(), IsEmpty());
}

TEST_F(VlmBackendTest, TimeoutIsRetried) {
  // Long enough for the fake server to check and answer the second attempt on a loaded machine.
  config_.request_timeout_s = 1.0;
  FakeHttpResponse hang;
  hang.hang = true;
  Script({hang, Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
  EXPECT_EQ(server_->requests().size(), 2u);
}

TEST_F(VlmBackendTest, DeadlineBoundsEverything) {
  FakeHttpResponse hang;
  hang.hang = true;
  Script({hang, hang, hang});
  auto backend = Backend();
  const EncodedImage image = Observation();
  const auto plan = backend->GenerateSubtasks(image, testing::BowlScene(), "put the blocks in the bowls",
                                              absl::Now() + absl::Seconds(1));
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kDeadlineExceeded) << plan.status();
  // The attempt's timeout was cut to the time left, so no second attempt was made.
  EXPECT_EQ(server_->requests().size(), 1u);
}

TEST_F(VlmBackendTest, ACallerWhoGoesAwayDuringTheExchangeAbortsItAndGetsNoFallback) {
  // The server never answers; the caller goes away once the request has arrived. Without cancellation the
  // attempt would wait out its 30 s timeout, retry, and then fall back to the rules backend.
  config_.request_timeout_s = 30.0;
  std::atomic<bool> gone{false};
  FakeHttpResponse hang;
  hang.hang = true;
  Script({hang, Ok(GoodPlan())});
  auto backend = Backend(/*fallback=*/true);
  absl::StatusOr<SubtaskPlan> plan;
  {
    // The handler runs on the server thread: mark the caller gone when the request arrives.
    std::thread watcher([&] {
      while (server_->requests().empty()) absl::SleepFor(absl::Milliseconds(5));
      gone = true;
    });
    plan = backend->GenerateSubtasks(
        Observation(), testing::BowlScene(), "put the blocks in the bowls",
        CallBounds(absl::Now() + absl::Seconds(60), [&gone] { return gone.load(); }));
    watcher.join();
  }
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled) << plan.status();
  EXPECT_THAT(plan.status().message(), HasSubstr("during the exchange"));
  EXPECT_EQ(server_->requests().size(), 1u);
  EXPECT_THAT(Sleeps(), IsEmpty());
}

TEST_F(VlmBackendTest, ACallerWhoGoesAwayDuringABackoffGetsNoFurtherAttempt) {
  Script({{503, {}, "", false}, Ok(GoodPlan())});
  auto backend = Backend(/*fallback=*/true);
  // Gone as soon as the backoff has begun (the first slice was slept).
  const auto plan = backend->GenerateSubtasks(
      Observation(), testing::BowlScene(), "put the blocks in the bowls",
      CallBounds(absl::Now() + absl::Seconds(30), [this] { return !Sleeps().empty(); }));
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled) << plan.status();
  EXPECT_THAT(plan.status().message(), HasSubstr("backoff"));
  EXPECT_EQ(server_->requests().size(), 1u);
  // The 500 ms backoff was cut after its first slice.
  EXPECT_THAT(Sleeps(), ElementsAre(ChatCompletionClient::kCancelCheckInterval));
}

TEST_F(VlmBackendTest, ACallerAlreadyGoneSendsNoRequest) {
  Script({Ok(GoodPlan())});
  auto backend = Backend(/*fallback=*/true);
  const auto plan =
      backend->GenerateSubtasks(Observation(), testing::BowlScene(), "put the blocks in the bowls",
                                CallBounds(absl::Now() + absl::Seconds(30), [] { return true; }));
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled) << plan.status();
  EXPECT_TRUE(server_->requests().empty());
}

TEST_F(VlmBackendTest, MalformedJsonIsRepairedWithTheReason) {
  Script({Ok("{\"subtasks\": [{\"id\": \"s1\", \"text\": }"), Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_THAT(bodies[1]["messages"][3]["content"].get<std::string>(), HasSubstr("not valid JSON"));
}

TEST_F(VlmBackendTest, WrongSchemaIsFailedPreconditionAfterRepair) {
  Script({Ok(R"({"subtasks": [{"id": 1}]})"), Ok(R"({"plan": []})")});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("no \"subtasks\""));
  EXPECT_THAT(Bodies()[1]["messages"][3]["content"].get<std::string>(), HasSubstr("subtasks[0].id is not a string"));
}

TEST_F(VlmBackendTest, CyclicPlanIsRejected) {
  const std::string cyclic =
      PlanJson({{"s1", "block_red", "bowl_red"}, {"s2", "block_blue", "bowl_blue"}}, {{"s2"}, {"s1"}});
  Script({Ok(cyclic), Ok(cyclic)});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("cycle"));
  EXPECT_THAT(Bodies()[1]["messages"][3]["content"].get<std::string>(), HasSubstr("cycle"));
}

TEST_F(VlmBackendTest, CyclicPlanRepaired) {
  Script({Ok(PlanJson({{"s1", "block_red", "bowl_red"}, {"s2", "block_blue", "bowl_blue"}}, {{"s2"}, {"s1"}})),
          Ok(GoodPlan())});
  ExpectGoodPlan(Generate());
}

TEST_F(VlmBackendTest, ObjectNotInSceneFallsBackToRulesWhenConfigured) {
  const std::string ghost = PlanJson({{"s1", "block_green", "bowl_green"}});
  Script({Ok(ghost), Ok(ghost)});
  const auto plan = Generate(/*fallback=*/true);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->backend, "rules");
  EXPECT_THAT(plan->fallback_reason, HasSubstr("block_green"));
  EXPECT_THAT(plan->fallback_reason, HasSubstr("FAILED_PRECONDITION"));
  EXPECT_EQ(plan->raw_model_text, ghost);
  EXPECT_EQ(plan->subtasks.size(), 3u);
}

TEST_F(VlmBackendTest, ObjectNotInSceneWithoutFallbackIsFailedPrecondition) {
  const std::string ghost = PlanJson({{"s1", "block_green", "bowl_green"}});
  Script({Ok(ghost), Ok(ghost)});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("\"block_green\", which is not in the scene"));
}

TEST_F(VlmBackendTest, BadRequestsFailBeforeAnyCallAndNeverFallBack) {
  auto backend = Backend(/*fallback=*/true);
  EXPECT_EQ(backend->GenerateSubtasks(Observation(), testing::BowlScene(), "  ", absl::Now() + absl::Seconds(5))
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EncodedImage broken = Observation();
  broken.data.resize(100);
  EXPECT_EQ(backend->GenerateSubtasks(broken, testing::BowlScene(), "put the blocks in the bowls",
                                      absl::Now() + absl::Seconds(5))
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EncodedImage wrong_size = Observation(ImageEncoding::kJpeg);
  wrong_size.width = 320;
  EXPECT_THAT(backend->GenerateSubtasks(wrong_size, testing::BowlScene(), "put the blocks in the bowls",
                                        absl::Now() + absl::Seconds(5))
                  .status()
                  .message(),
              HasSubstr("640x480"));
  EXPECT_TRUE(server_->requests().empty());
}

TEST_F(VlmBackendTest, UnreachableServerIsUnavailableOrFallsBack) {
  config_.base_url = "http://127.0.0.1:1/v1";
  config_.max_attempts = 2;
  auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kUnavailable) << plan.status();
  plan = Generate(/*fallback=*/true);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->backend, "rules");
  EXPECT_THAT(plan->fallback_reason, HasSubstr("UNAVAILABLE"));
}

TEST_F(VlmBackendTest, InferPrecedenceMergesPredecessors) {
  auto rules = *RulesBackend::Create(RulesBackendConfig{});
  auto stack = rules->GenerateSubtasks(EncodedImage{}, testing::StackScene(), "stack the blocks on the green zone",
                                       absl::InfiniteFuture());
  ASSERT_TRUE(stack.ok()) << stack.status();
  Script({Ok(R"({"subtasks": [{"id": "s1", "predecessors": []}, {"id": "s2", "predecessors": ["s1"]}]})"),
          Ok(R"({"subtasks": [{"id": "s1", "predecessors": []}, {"id": "s2", "predecessors": ["s1"]},
                              {"id": "s3", "predecessors": ["s2"]}]})")});
  const auto plan = Backend()->InferPrecedence(stack->subtasks, Observation(), testing::StackScene(),
                                               absl::Now() + absl::Seconds(30));
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->backend, "vlm");
  EXPECT_THAT(plan->subtasks[2].predecessors, ElementsAre("s2"));
  EXPECT_EQ(plan->subtasks[2].pick.object_id, stack->subtasks[2].pick.object_id);
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_THAT(bodies[1]["messages"][3]["content"].get<std::string>(), HasSubstr("leaves out subtasks s3"));
  EXPECT_EQ(bodies[0]["response_format"]["json_schema"]["name"], "subtask_precedence");
}

TEST_F(VlmBackendTest, DescribeSceneReturnsTheCaptionWithoutReasoning) {
  Script({Ok("<think>three blocks</think>A red, a blue and a gray block lie left of four bowls.")});
  const auto caption =
      Backend()->DescribeScene(Observation(), testing::BowlScene(), absl::Now() + absl::Seconds(30));
  ASSERT_TRUE(caption.ok()) << caption.status();
  EXPECT_EQ(caption->text, "A red, a blue and a gray block lie left of four bowls.");
  EXPECT_EQ(caption->backend, "vlm");
}

TEST_F(VlmBackendTest, GarbageSuccessBodyIsUnavailable) {
  Script({{200, {}, "<html>proxy error</html>", false}});
  const auto plan = Generate();
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(plan.status().message(), HasSubstr("not JSON"));
}

TEST_F(VlmBackendTest, CreateRejectsBadConfig) {
  VlmBackendConfig config = config_;
  config.prompt_dir = "/nonexistent";
  EXPECT_EQ(VlmBackend::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
  config = config_;
  config.base_url = "ftp://x";
  EXPECT_EQ(VlmBackend::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
  config = config_;
  config.max_attempts = 0;
  EXPECT_EQ(VlmBackend::Create(config).status().code(), absl::StatusCode::kInvalidArgument);
}

// Issue 20: the prompt carries quantities, sequencing as predecessors and refusals; the schema lets the model
// refuse; a refusal is INVALID_ARGUMENT naming the word, with no repair round and no rules fallback.
TEST_F(VlmBackendTest, PromptAndSchemaAskForQuantitiesSequencingAndRefusals) {
  Script({Ok(GoodPlan())});
  ASSERT_TRUE(Generate().ok());
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 1u);
  const std::string system = bodies[0]["messages"][0]["content"].get<std::string>();
  EXPECT_THAT(system, HasSubstr("\"two of the blocks\" is exactly two subtasks"));
  EXPECT_THAT(system, HasSubstr("\"first A, then B\""));
  EXPECT_THAT(system, HasSubstr("starting with the red one"));
  EXPECT_THAT(system, HasSubstr("except the red one"));
  EXPECT_THAT(system, HasSubstr("a refusal naming that word"));
  const json& schema = bodies[0]["response_format"]["json_schema"]["schema"];
  EXPECT_THAT(schema["required"], ::testing::UnorderedElementsAre("subtasks", "refusal"));
  const json& refusal = schema["properties"]["refusal"]["anyOf"];
  ASSERT_EQ(refusal.size(), 2u);
  EXPECT_EQ(refusal[0]["type"], "null");
  EXPECT_THAT(refusal[1]["required"], ::testing::UnorderedElementsAre("word", "reason"));
}

TEST_F(VlmBackendTest, SequencingPredecessorsFromTheModelArePassedOn) {
  Script({Ok(PlanJson({{"s1", "block_red", "bowl_red"}, {"s2", "block_blue", "bowl_blue"}}, {{}, {"s1"}}))});
  const auto plan = Backend()->GenerateSubtasks(Observation(), testing::BowlScene(),
                                                "first put the red block in the red bowl, then the blue one",
                                                absl::Now() + absl::Seconds(30));
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->subtasks.size(), 2u);
  EXPECT_THAT(plan->subtasks[1].predecessors, ElementsAre("s1"));
}

TEST_F(VlmBackendTest, ARefusalInTheReplyIsInvalidArgumentNamingTheWord) {
  const std::string refusal =
      json{{"subtasks", json::array()}, {"refusal", {{"word", "heavy"}, {"reason", "no block is said to be heavy"}}}}
          .dump();
  for (bool fallback : {false, true}) {
    Script({Ok(refusal), Ok(GoodPlan())});
    const size_t before = server_->requests().size();
    const auto plan = Backend(fallback)->GenerateSubtasks(Observation(), testing::BowlScene(),
                                                          "put the heavy blocks in the bowls",
                                                          absl::Now() + absl::Seconds(30));
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument) << "fallback=" << fallback;
    EXPECT_THAT(plan.status().message(), HasSubstr("\"heavy\""));
    EXPECT_THAT(plan.status().message(), HasSubstr("no block is said to be heavy"));
    EXPECT_EQ(server_->requests().size(), before + 1) << "a refusal gets no repair round";
  }
}

TEST_F(VlmBackendTest, AMalformedRefusalIsRepaired) {
  Script({Ok(json{{"subtasks", json::array()}, {"refusal", {{"word", 7}}}}.dump()), Ok(GoodPlan())});
  const auto plan = Generate();
  ASSERT_TRUE(plan.ok()) << plan.status();
  const std::vector<json> bodies = Bodies();
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_THAT(bodies[1]["messages"].back()["content"].get<std::string>(), HasSubstr("refusal.word"));
}

}  // namespace
}  // namespace exs2d::subtask
