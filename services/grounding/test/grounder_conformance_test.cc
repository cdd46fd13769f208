// The shared conformance suite of the Grounder interface (grounder.h): every backend, the classical one and
// the model one on both runtimes (in-process OpenCV DNN, remote KServe through a fake server), must honour the
// same contract on the same synthetic scenes: the named object is picked on its top, placed in its target,
// masks live on the request's grid, and bad input, missing objects and expired deadlines get their codes. The
// model backend runs the tiny test models (backends/model/test/make_test_models.py), so the suite checks
// behaviour, not identical numbers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/learned_grounder.h"
#include "services/grounding/backends/model/kserve_runtime.h"
#include "services/grounding/backends/model/model_grounder.h"
#include "services/grounding/backends/model/opencv_dnn_runtime.h"
#include "services/grounding/backends/model/test/fake_kserve_server.h"
#include "services/grounding/backends/model/test/test_models.h"
#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;
using ::testing::HasSubstr;

// A backend under test, with whatever must outlive it (the fake model server).
struct BackendUnderTest {
  std::unique_ptr<testing::FakeKServeServer> server;
  std::shared_ptr<const Grounder> grounder;
};

struct BackendFactory {
  std::string name;
  std::function<absl::StatusOr<BackendUnderTest>()> make;
};

absl::StatusOr<BackendUnderTest> Classical() {
  // Built once (rendering 36-rotation templates takes seconds); a Grounder is const and shareable.
  static const absl::StatusOr<std::shared_ptr<const Grounder>>* shared = [] {
    auto g = ClassicalGrounder::Create();
    if (!g.ok()) return new absl::StatusOr<std::shared_ptr<const Grounder>>(g.status());
    return new absl::StatusOr<std::shared_ptr<const Grounder>>(std::shared_ptr<const Grounder>(std::move(*g)));
  }();
  if (!shared->ok()) return shared->status();
  BackendUnderTest b;
  b.grounder = **shared;
  return b;
}

// The learned single-arm agent with the committed weights (backends/learned/weights), loaded once and shared
// by every case like the classical backend.
absl::StatusOr<BackendUnderTest> Learned() {
  static const absl::StatusOr<std::shared_ptr<const Grounder>>* shared = [] {
    const char* root = std::getenv("EXS2D_SOURCE_DIR");
    learned::LearnedConfig config;
    config.model_path = (root != nullptr ? std::string(root) + "/" : std::string()) +
                        "services/grounding/backends/learned/weights/exs2d_learned.pt";
    auto g = learned::LearnedGrounder::Create(config);
    if (!g.ok()) return new absl::StatusOr<std::shared_ptr<const Grounder>>(g.status());
    return new absl::StatusOr<std::shared_ptr<const Grounder>>(
        std::shared_ptr<const Grounder>(std::move(*g)));
  }();
  if (!shared->ok()) return shared->status();
  BackendUnderTest b;
  b.grounder = **shared;
  return b;
}

absl::StatusOr<BackendUnderTest> ModelOnnx() {
  auto dir = testing::TestModelDir();
  if (!dir.ok()) return dir.status();
  BackendUnderTest b;
  auto g = ModelGrounder::Create(testing::TestModelConfig(*dir));
  if (!g.ok()) return g.status();
  b.grounder = std::move(*g);
  return b;
}

absl::StatusOr<BackendUnderTest> ModelKServe() {
  auto dir = testing::TestModelDir();
  if (!dir.ok()) return dir.status();
  auto served = OpenCvDnnRuntime::Create(testing::TestModelPaths(*dir), 2);
  if (!served.ok()) return served.status();
  BackendUnderTest b;
  b.server = testing::FakeKServeServer::Start(
      {{"owlvit", "detector"}, {"sam", "segmenter"}, {"cliport_pick", "pick"}, {"cliport_place", "place"}},
      std::move(*served));
  if (b.server == nullptr) return absl::InternalError("fake KServe server did not start");
  ModelBackendConfig config = testing::TestModelConfig(*dir);
  config.runtime = "kserve";
  config.kserve_target = b.server->address();
  config.ready_timeout_s = 10;
  auto g = ModelGrounder::Create(config);
  if (!g.ok()) return g.status();
  b.grounder = std::move(*g);
  return b;
}

class GrounderConformanceTest : public ::testing::TestWithParam<BackendFactory> {
 protected:
  void SetUp() override {
    auto backend = GetParam().make();
    ASSERT_TRUE(backend.ok()) << backend.status();
    backend_ = std::move(*backend);
  }
  const Grounder& grounder() const { return *backend_.grounder; }

  static WorkspaceBounds Workspace() { return testing::DefaultCellWorkspace(); }
  static HeightmapGeometry Grid(const Grounder& g) {
    return HeightmapGeometry::Create(Workspace(), g.pixel_size_m()).value();
  }
  // One object per colour (the model's test detector only sees colour).
  static Observation Scene() {
    testing::SyntheticScene scene;
    scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20).AddBlock("green", 0.40, 0.05, 0.0);
    return scene.Render();
  }
  static domain::ObjectRef Ref(ObjectCategory category, const std::string& color) {
    domain::ObjectRef ref;
    ref.category = category;
    ref.color = color;
    ref.description = color + " " + std::string(domain::CategoryName(category));
    return ref;
  }
  static GroundSubtaskRequest Request(const Observation& obs, domain::ObjectRef pick, domain::ObjectRef target) {
    GroundSubtaskRequest r;
    r.observation = obs;
    r.workspace = Workspace();
    r.subtask.id = "s1";
    r.subtask.pick = std::move(pick);
    r.subtask.target = std::move(target);
    return r;
  }

  BackendUnderTest backend_;
};

TEST_P(GrounderConformanceTest, PicksTheNamedObjectOnItsTopAndPlacesItInTheTarget) {
  GroundSubtaskRequest request = Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  request.want_affordance_maps = true;
  const auto result = grounder().GroundSubtask(request);
  ASSERT_TRUE(result.ok()) << result.status();
  // On the 4 cm red block (half size 2 cm), at its top.
  EXPECT_LT((result->pick.position_m.head<2>() - Eigen::Vector2d(0.25, 0.20)).norm(), 0.02);
  EXPECT_NEAR(result->pick.position_m.z(), 0.04, 0.006);
  // Inside the 12 cm bowl, released above its floor by about the block's height.
  EXPECT_LT((result->place.position_m.head<2>() - Eigen::Vector2d(0.35, -0.20)).norm(), 0.05);
  EXPECT_NEAR(result->object_height_m, 0.04, 0.008);
  EXPECT_GT(result->place.position_m.z(), result->object_height_m - 1e-9);
  EXPECT_LT(result->place.position_m.z(), 0.04 + 0.04);
  EXPECT_GE(result->confidence, 0.0);
  EXPECT_LE(result->confidence, 1.0);
  const HeightmapGeometry grid = Grid(grounder());
  ASSERT_EQ(result->pick_mask.size(), grid.size());
  ASSERT_EQ(result->place_mask.size(), grid.size());
  EXPECT_EQ(result->pick_mask.at<uint8_t>(grid.WorldToBin(0.25, 0.20)), 255);
  EXPECT_EQ(result->place_mask.at<uint8_t>(grid.WorldToBin(0.35, -0.20 + 0.03)), 255);
  EXPECT_EQ(result->pick_mask.at<uint8_t>(grid.WorldToBin(0.40, 0.05)), 0);  // Not the distractor.
  EXPECT_FALSE(result->pick_affordance.empty());
  EXPECT_FALSE(result->place_affordance.empty());
}

TEST_P(GrounderConformanceTest, EveryMaskModeGroundsInsideTheWorkspace) {
  for (MaskMode mode : {MaskMode::kAdaptive, MaskMode::kFixed, MaskMode::kNone}) {
    GroundSubtaskRequest request =
        Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
    request.mask_mode = mode;
    request.refine = mode == MaskMode::kAdaptive;
    const auto result = grounder().GroundSubtask(request);
    ASSERT_TRUE(result.ok()) << MaskModeName(mode) << ": " << result.status();
    for (const Eigen::Vector3d& p : {result->pick.position_m, result->place.position_m}) {
      EXPECT_GE(p.x(), 0.14 - 1e-9);
      EXPECT_LE(p.x(), 0.49 + 1e-9);
      EXPECT_GE(p.y(), -0.45 - 1e-9);
      EXPECT_LE(p.y(), 0.45 + 1e-9);
      EXPECT_GE(p.z(), 0.0);
    }
  }
}

TEST_P(GrounderConformanceTest, YawsAreWrappedAndIdsNameTheDescribedObjects) {
  const Observation obs = Scene();
  const auto scene = grounder().DescribeScene(obs, Workspace(), absl::InfiniteFuture());
  ASSERT_TRUE(scene.ok()) << scene.status();
  const auto result = grounder().GroundSubtask(
      Request(obs, Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue")));
  ASSERT_TRUE(result.ok()) << result.status();
  for (double yaw : {result->pick.yaw_rad, result->place.yaw_rad}) {
    EXPECT_GT(yaw, -M_PI);
    EXPECT_LE(yaw, M_PI);
  }
  // Ids are optional (grounder.h), but one that is given names the object DescribeScene saw there.
  auto described = [&](const std::string& id) -> const domain::SceneObject* {
    for (const domain::SceneObject& o : scene->scene.objects) {
      if (o.id == id) return &o;
    }
    return nullptr;
  };
  if (!result->pick_object_id.empty()) {
    const domain::SceneObject* picked = described(result->pick_object_id);
    ASSERT_NE(picked, nullptr) << result->pick_object_id << " not in: " << scene->scene.text;
    EXPECT_EQ(picked->category, ObjectCategory::kBlock);
    EXPECT_EQ(picked->color, "red");
  }
  if (!result->place_object_id.empty()) {
    const domain::SceneObject* target = described(result->place_object_id);
    ASSERT_NE(target, nullptr) << result->place_object_id << " not in: " << scene->scene.text;
    EXPECT_EQ(target->category, ObjectCategory::kBowl);
    EXPECT_EQ(target->color, "blue");
  }
}

TEST_P(GrounderConformanceTest, AffordanceMapsAreMaxPooledGridMapsOnlyWhenAskedFor) {
  GroundSubtaskRequest request =
      Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  const auto without = grounder().GroundSubtask(request);
  ASSERT_TRUE(without.ok()) << without.status();
  EXPECT_TRUE(without->pick_affordance.empty());
  EXPECT_TRUE(without->place_affordance.empty());
  request.want_affordance_maps = true;
  request.affordance_downsample = 4;
  const auto with = grounder().GroundSubtask(request);
  ASSERT_TRUE(with.ok()) << with.status();
  const HeightmapGeometry grid = Grid(grounder());
  const cv::Size pooled((grid.cols() + 3) / 4, (grid.rows() + 3) / 4);
  for (const cv::Mat& map : {with->pick_affordance, with->place_affordance}) {
    EXPECT_EQ(map.type(), CV_32FC1);
    EXPECT_EQ(map.size(), pooled);
  }
  // Asking for the maps changes no decision.
  EXPECT_EQ(with->pick.position_m, without->pick.position_m);
  EXPECT_EQ(with->place.position_m, without->place.position_m);
  EXPECT_EQ(with->place.yaw_rad, without->place.yaw_rad);
}

// grounder.h: one instance is shared by every worker of a process. Calls running at once must answer as a
// call alone does (no state shared between calls, no data race on a model).
TEST_P(GrounderConformanceTest, ConcurrentCallsAnswerAsACallAlone) {
  const GroundSubtaskRequest request =
      Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  const auto alone = grounder().GroundSubtask(request);
  ASSERT_TRUE(alone.ok()) << alone.status();
  constexpr int kCalls = 4;
  std::vector<absl::StatusOr<GroundingResult>> results(kCalls, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int i = 0; i < kCalls; ++i) {
    threads.emplace_back([&, i] { results[i] = grounder().GroundSubtask(request); });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kCalls; ++i) {
    ASSERT_TRUE(results[i].ok()) << "call " << i << ": " << results[i].status();
    EXPECT_EQ(results[i]->pick.position_m, alone->pick.position_m) << "call " << i;
    EXPECT_EQ(results[i]->place.position_m, alone->place.position_m) << "call " << i;
    EXPECT_EQ(results[i]->place.yaw_rad, alone->place.yaw_rad) << "call " << i;
    EXPECT_EQ(results[i]->pick_object_id, alone->pick_object_id) << "call " << i;
  }
}

TEST_P(GrounderConformanceTest, AMissingObjectIsNotFoundNamingWhatWasSearched) {
  const auto result =
      grounder().GroundSubtask(Request(Scene(), Ref(ObjectCategory::kBlock, "yellow"), Ref(ObjectCategory::kBowl, "blue")));
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound) << result.status();
  EXPECT_THAT(result.status().message(), HasSubstr("yellow"));
}

TEST_P(GrounderConformanceTest, BadInputIsInvalidArgument) {
  Observation broken = Scene();
  broken.depth_m = cv::Mat();
  EXPECT_EQ(grounder().DescribeScene(broken, Workspace(), absl::InfiniteFuture()).status().code(),
            absl::StatusCode::kInvalidArgument);
  WorkspaceBounds bad = Workspace();
  bad.y_min_m = bad.y_max_m + 1.0;
  const auto workspace = grounder().DescribeScene(Scene(), bad, absl::InfiniteFuture());
  EXPECT_EQ(workspace.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(workspace.status().message(), HasSubstr("workspace"));
  GroundSubtaskRequest unnamed = Request(Scene(), domain::ObjectRef{}, Ref(ObjectCategory::kBowl, "blue"));
  EXPECT_EQ(grounder().GroundSubtask(unnamed).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_P(GrounderConformanceTest, AGripperCellIsGroundedForFingersOrRefusedNamingTheEndEffector) {
  // The cell's tool comes with every request. Only the classical backend chooses grasps for two fingers; the
  // learned and model backends' networks pick a suction point, so a gripper cell is refused, never served a
  // suction grasp it cannot make.
  GroundSubtaskRequest request =
      Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  request.end_effector.kind = EndEffectorKind::kParallelGripper;
  request.end_effector.stroke_m = 0.07;
  request.end_effector.finger_width_m = 0.02;
  request.end_effector.finger_thickness_m = 0.008;
  request.end_effector.grasp_depth_m = 0.015;
  const auto result = grounder().GroundSubtask(request);
  if (GetParam().name == "classical") {
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_LT((result->pick.position_m.head<2>() - Eigen::Vector2d(0.25, 0.20)).norm(), 0.02);
    return;
  }
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition) << result.status();
  EXPECT_THAT(result.status().message(),
              HasSubstr("end_effector: the cell's arms hold with a parallel gripper"));
  request.end_effector = EndEffector{};
  request.end_effector.kind = EndEffectorKind::kSuction;
  EXPECT_TRUE(grounder().GroundSubtask(request).ok());
}

TEST_P(GrounderConformanceTest, AnExpiredDeadlineIsDeadlineExceeded) {
  GroundSubtaskRequest request = Request(Scene(), Ref(ObjectCategory::kBlock, "red"), Ref(ObjectCategory::kBowl, "blue"));
  request.deadline = absl::Now() - absl::Seconds(1);
  EXPECT_EQ(grounder().GroundSubtask(request).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(grounder().DescribeScene(Scene(), Workspace(), absl::InfinitePast()).status().code(),
            absl::StatusCode::kDeadlineExceeded);
}

TEST_P(GrounderConformanceTest, DetectAndSegmentCoverTheQueriedObject) {
  const Observation obs = Scene();
  const HeightmapGeometry grid = Grid(grounder());
  const auto detections = grounder().Detect(obs, Workspace(), {"red block"}, absl::InfiniteFuture());
  ASSERT_TRUE(detections.ok()) << detections.status();
  ASSERT_FALSE(detections->empty());
  const Detection& best = detections->front();
  EXPECT_EQ(best.query, "red block");
  EXPECT_TRUE(best.box_px.contains(grid.WorldToBin(0.25, 0.20)));
  EXPECT_LT((best.center_xy_m - Eigen::Vector2d(0.25, 0.20)).norm(), 0.02);
  const auto mask = grounder().Segment(obs, Workspace(), best.box_px, absl::InfiniteFuture());
  ASSERT_TRUE(mask.ok()) << mask.status();
  ASSERT_EQ(mask->mask.size(), grid.size());
  EXPECT_EQ(mask->mask.at<uint8_t>(grid.WorldToBin(0.25, 0.20)), 255);
  EXPECT_EQ(mask->mask.at<uint8_t>(grid.WorldToBin(0.35, -0.20)), 0);
  EXPECT_GE(mask->score, 0.0);
  EXPECT_LE(mask->score, 1.0);
}

TEST_P(GrounderConformanceTest, DescribeSceneListsObjectsWithGridSizedMasks) {
  const auto scene = grounder().DescribeScene(Scene(), Workspace(), absl::InfiniteFuture());
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->masks.size(), scene->scene.objects.size());
  const HeightmapGeometry grid = Grid(grounder());
  const domain::SceneObject* red = nullptr;
  for (size_t i = 0; i < scene->masks.size(); ++i) {
    EXPECT_EQ(scene->masks[i].size(), grid.size());
    const domain::SceneObject& o = scene->scene.objects[i];
    if (o.category == ObjectCategory::kBlock && o.color == "red") red = &o;
  }
  ASSERT_NE(red, nullptr) << scene->scene.text;
  EXPECT_LT((Eigen::Vector2d(red->pose.x_m, red->pose.y_m) - Eigen::Vector2d(0.25, 0.20)).norm(), 0.015);
  EXPECT_NEAR(red->top_height_m, 0.04, 0.006);
  EXPECT_THAT(scene->scene.text, HasSubstr(red->id));
}

INSTANTIATE_TEST_SUITE_P(Backends, GrounderConformanceTest,
                         ::testing::Values(BackendFactory{"classical", Classical},
                                           BackendFactory{"learned", Learned},
                                           BackendFactory{"model_onnx", ModelOnnx},
                                           BackendFactory{"model_kserve", ModelKServe}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace exs2d::grounding
