// The gRPC service end to end in process: a server on 127.0.0.1:0 with GroundingServiceImpl over the
// classical backend, called through a real stub with observations encoded on the wire.
#include "services/grounding/grounding_service.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "common/observation/proto_observation.h"
#include "google/protobuf/util/message_differencer.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/grounding_conversions.h"
#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using ::testing::HasSubstr;
namespace v1 = exs2d::grounding::v1;

common::v1::Observation Encode(const Observation& obs) {
  return observation::Encode(obs, ImageEncoding::kRawRgb8, ImageEncoding::kRawDepthF32).value();
}

// Passes calls through and records the deadline each one received.
class RecordingGrounder final : public Grounder {
 public:
  explicit RecordingGrounder(std::shared_ptr<const Grounder> inner) : inner_(std::move(inner)) {}
  double pixel_size_m() const override { return inner_->pixel_size_m(); }
  absl::string_view backend_name() const override { return inner_->backend_name(); }
  absl::StatusOr<SceneResult> DescribeScene(const Observation& o, const WorkspaceBounds& w,
                                            absl::Time deadline) const override {
    Record(deadline);
    return inner_->DescribeScene(o, w, deadline);
  }
  absl::StatusOr<std::vector<Detection>> Detect(const Observation& o, const WorkspaceBounds& w,
                                                const std::vector<std::string>& q, absl::Time deadline) const override {
    Record(deadline);
    return inner_->Detect(o, w, q, deadline);
  }
  absl::StatusOr<SegmentResult> Segment(const Observation& o, const WorkspaceBounds& w, const cv::Rect& box,
                                        absl::Time deadline) const override {
    Record(deadline);
    return inner_->Segment(o, w, box, deadline);
  }
  absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const override {
    Record(request.deadline);
    return inner_->GroundSubtask(request);
  }
  absl::Time last_deadline() const {
    absl::MutexLock lock(&mutex_);
    return last_;
  }

 private:
  void Record(absl::Time deadline) const {
    absl::MutexLock lock(&mutex_);
    last_ = deadline;
  }
  std::shared_ptr<const Grounder> inner_;
  mutable absl::Mutex mutex_;
  mutable absl::Time last_ ABSL_GUARDED_BY(mutex_);
};

class GroundingServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { classical_ = ClassicalGrounder::Create().value().release(); }
  static void TearDownTestSuite() { delete classical_; }

  void SetUp() override {
    recording_ = std::make_shared<RecordingGrounder>(
        std::shared_ptr<const Grounder>(classical_, [](const Grounder*) {}));
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = v1::GroundingService::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override { server_->Shutdown(); }

  void Ready() { service_.SetGrounder(recording_); }

  static std::unique_ptr<grpc::ClientContext> Context(absl::Duration timeout = absl::Seconds(30)) {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
    return context;
  }

  static v1::GroundSubtaskRequest BlockIntoBowl(const Observation& obs, const std::string& block_color) {
    v1::GroundSubtaskRequest request;
    *request.mutable_observation() = Encode(obs);
    *request.mutable_workspace() = WorkspaceToProto(testing::DefaultCellWorkspace());
    request.mutable_subtask()->set_id("s1");
    request.mutable_subtask()->mutable_pick()->set_category(common::v1::OBJECT_CATEGORY_BLOCK);
    request.mutable_subtask()->mutable_pick()->set_color(block_color);
    request.mutable_subtask()->mutable_target()->set_category(common::v1::OBJECT_CATEGORY_BOWL);
    request.mutable_subtask()->mutable_target()->set_color("blue");
    request.set_mask_mode(v1::MASK_MODE_ADAPTIVE);
    return request;
  }

  static Observation Scene() {
    testing::SyntheticScene scene;
    scene.AddBlock("red", 0.25, 0.20, 0.3).AddBowl("blue", 0.35, -0.20);
    return scene.Render();
  }

  static ClassicalGrounder* classical_;
  std::shared_ptr<RecordingGrounder> recording_;
  GroundingServiceImpl service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::GroundingService::Stub> stub_;
};
ClassicalGrounder* GroundingServiceTest::classical_ = nullptr;

TEST_F(GroundingServiceTest, GroundSubtaskOnARenderReturnsTopDownPoses) {
  Ready();
  v1::GroundSubtaskRequest request = BlockIntoBowl(Scene(), "red");
  request.set_include_affordance_maps(true);
  v1::GroundSubtaskResponse response;
  const grpc::Status status = stub_->GroundSubtask(Context().get(), request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const common::v1::GroundedAction& action = response.action();
  EXPECT_EQ(action.subtask_id(), "s1");
  EXPECT_EQ(response.backend(), "classical");
  EXPECT_NEAR(action.pick_pose().position_m().x(), 0.25, 0.01);
  EXPECT_NEAR(action.pick_pose().position_m().y(), 0.20, 0.01);
  EXPECT_NEAR(action.pick_pose().position_m().z(), 0.04, 0.004);
  // Tool z points down: the quaternion is a half turn about a horizontal axis (w = 0, z = 0).
  EXPECT_NEAR(action.pick_pose().orientation().w(), 0.0, 1e-9);
  EXPECT_NEAR(action.pick_pose().orientation().z(), 0.0, 1e-9);
  EXPECT_NEAR(action.place_pose().position_m().x(), 0.35, 0.01);
  EXPECT_NEAR(action.place_pose().position_m().y(), -0.20, 0.01);
  // Tool tip at release: the bowl floor plus the held block.
  EXPECT_NEAR(action.place_pose().position_m().z(), 0.004 + 0.04, 0.005);
  EXPECT_NEAR(action.object_height_m(), 0.04, 0.003);
  EXPECT_NEAR(action.object_size_x_m(), 0.04, 0.005);
  EXPECT_GT(action.confidence(), 0.5);
  EXPECT_LE(action.confidence(), 1.0);
  EXPECT_EQ(response.pick_mask().mask().width(), 112u);
  EXPECT_EQ(response.pick_mask().mask().height(), 288u);
  EXPECT_EQ(response.pick_mask().mask().encoding(), common::v1::IMAGE_ENCODING_RAW_MONO8);
  EXPECT_FALSE(response.pick_mask().object_id().empty());
  EXPECT_EQ(response.pick_affordance().encoding(), common::v1::IMAGE_ENCODING_RAW_MONO8);
  EXPECT_GT(response.pick_affordance().data().size(), 0u);
}

TEST_F(GroundingServiceTest, ABadObservationIsInvalidArgumentNamingTheField) {
  Ready();
  v1::GroundSubtaskRequest request = BlockIntoBowl(Scene(), "red");
  request.mutable_observation()->mutable_depth()->set_data("short");
  v1::GroundSubtaskResponse response;
  grpc::Status status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("observation.depth"));

  v1::DescribeSceneRequest empty;
  v1::DescribeSceneResponse described;
  status = stub_->DescribeScene(Context().get(), empty, &described);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("observation"));

  request = BlockIntoBowl(Scene(), "red");
  request.clear_workspace();
  status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("workspace"));

  request = BlockIntoBowl(Scene(), "red");
  request.set_mask_mode(static_cast<v1::MaskMode>(42));
  status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("mask_mode"));
}

TEST_F(GroundingServiceTest, AMissingObjectIsNotFoundWithWhatWasSearchedAndSeen) {
  Ready();
  v1::GroundSubtaskResponse response;
  const grpc::Status status = stub_->GroundSubtask(Context().get(), BlockIntoBowl(Scene(), "green"), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(status.error_message(), HasSubstr("color=green"));
  EXPECT_THAT(status.error_message(), HasSubstr("block_red_0"));
}

TEST_F(GroundingServiceTest, DeadlinesReachTheBackendAndExpireAsDeadlineExceeded) {
  Ready();
  v1::GroundSubtaskResponse response;
  const absl::Time before = absl::Now();
  ASSERT_TRUE(stub_->GroundSubtask(Context(absl::Seconds(20)).get(), BlockIntoBowl(Scene(), "red"), &response).ok());
  // The backend got the client's deadline (within the transport's rounding), not "infinite".
  EXPECT_GT(recording_->last_deadline(), before + absl::Seconds(19));
  EXPECT_LT(recording_->last_deadline(), absl::Now() + absl::Seconds(21));

  const grpc::Status expired =
      stub_->GroundSubtask(Context(absl::Microseconds(1)).get(), BlockIntoBowl(Scene(), "red"), &response);
  EXPECT_EQ(expired.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST_F(GroundingServiceTest, BackendCallsAreUnavailableUntilTheBackendIsReady) {
  v1::GroundSubtaskResponse response;
  const grpc::Status status = stub_->GroundSubtask(Context().get(), BlockIntoBowl(Scene(), "red"), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(status.error_message(), HasSubstr("loading"));
  // ComputeHeightmap needs no backend.
  v1::ComputeHeightmapRequest heightmap;
  *heightmap.mutable_observation() = Encode(Scene());
  *heightmap.mutable_workspace() = WorkspaceToProto(testing::DefaultCellWorkspace());
  v1::ComputeHeightmapResponse map;
  ASSERT_TRUE(stub_->ComputeHeightmap(Context().get(), heightmap, &map).ok());
  EXPECT_EQ(map.heightmap().width(), 112u);
  EXPECT_EQ(map.heightmap().height(), 288u);
  EXPECT_EQ(map.heightmap().encoding(), common::v1::IMAGE_ENCODING_RAW_DEPTH_F32);
  EXPECT_EQ(map.heightmap().data().size(), 112u * 288u * 4u);
  EXPECT_EQ(map.colormap().data().size(), 112u * 288u * 3u);
  EXPECT_DOUBLE_EQ(map.pixel_size_m(), 0.003125);
}

TEST_F(GroundingServiceTest, DescribeDetectAndSegmentAgree) {
  Ready();
  const common::v1::Observation obs = Encode(Scene());
  v1::DescribeSceneRequest describe;
  *describe.mutable_observation() = obs;
  *describe.mutable_workspace() = WorkspaceToProto(testing::DefaultCellWorkspace());
  describe.set_include_masks(true);
  v1::DescribeSceneResponse scene;
  ASSERT_TRUE(stub_->DescribeScene(Context().get(), describe, &scene).ok());
  ASSERT_EQ(scene.scene().objects_size(), 2);
  ASSERT_EQ(scene.masks_size(), 2);
  EXPECT_EQ(scene.masks(0).object_id(), scene.scene().objects(0).id());
  EXPECT_DOUBLE_EQ(scene.pixel_size_m(), 0.003125);
  EXPECT_THAT(scene.scene().text(), HasSubstr("red block"));

  v1::DetectRequest detect;
  *detect.mutable_observation() = obs;
  *detect.mutable_workspace() = describe.workspace();
  detect.add_queries("blue bowl");
  v1::DetectResponse detections;
  ASSERT_TRUE(stub_->Detect(Context().get(), detect, &detections).ok());
  ASSERT_EQ(detections.detections_size(), 1);

  v1::SegmentRequest segment;
  *segment.mutable_observation() = obs;
  *segment.mutable_workspace() = describe.workspace();
  *segment.mutable_box() = detections.detections(0).box();
  v1::SegmentResponse mask;
  ASSERT_TRUE(stub_->Segment(Context().get(), segment, &mask).ok());
  EXPECT_EQ(mask.mask().object_id(), detections.detections(0).object_id());
  EXPECT_GT(mask.score(), 0.0);

  detect.clear_queries();
  EXPECT_EQ(stub_->Detect(Context().get(), detect, &detections).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(GroundingServiceTest, ConcurrentCallsShareOneBackendSafely) {
  Ready();
  const v1::GroundSubtaskRequest request = BlockIntoBowl(Scene(), "red");
  constexpr int kThreads = 4;
  std::vector<v1::GroundSubtaskResponse> responses(kThreads);
  std::vector<grpc::Status> statuses(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] { statuses[i] = stub_->GroundSubtask(Context().get(), request, &responses[i]); });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    ASSERT_TRUE(statuses[i].ok()) << statuses[i].error_message();
    EXPECT_EQ(responses[i].action().SerializeAsString(), responses[0].action().SerializeAsString());
  }
}

TEST_F(GroundingServiceTest, GroundSubtaskByObservationIdMatchesGroundingOnTheFrame) {
  Ready();
  const v1::GroundSubtaskRequest with_frame = BlockIntoBowl(Scene(), "red");
  v1::DescribeSceneRequest describe;
  *describe.mutable_observation() = with_frame.observation();
  *describe.mutable_workspace() = with_frame.workspace();
  v1::DescribeSceneResponse described;
  ASSERT_TRUE(stub_->DescribeScene(Context().get(), describe, &described).ok());
  ASSERT_FALSE(described.observation_id().empty());
  EXPECT_EQ(described.observation_id(), ObservationIdOf(with_frame.observation()));

  v1::GroundSubtaskRequest by_id = with_frame;
  by_id.clear_observation();
  by_id.set_observation_id(described.observation_id());
  v1::GroundSubtaskResponse from_id;
  const grpc::Status status = stub_->GroundSubtask(Context().get(), by_id, &from_id);
  ASSERT_TRUE(status.ok()) << status.error_message();
  v1::GroundSubtaskResponse from_frame;
  ASSERT_TRUE(stub_->GroundSubtask(Context().get(), with_frame, &from_frame).ok());
  EXPECT_EQ(from_id.action().SerializeAsString(), from_frame.action().SerializeAsString());
}

TEST_F(GroundingServiceTest, AnObservationIdTheReplicaDoesNotHoldIsFailedPrecondition) {
  Ready();
  v1::GroundSubtaskRequest request = BlockIntoBowl(Scene(), "red");
  const std::string id = ObservationIdOf(request.observation());
  request.clear_observation();
  request.set_observation_id(id);
  v1::GroundSubtaskResponse response;
  grpc::Status status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("observation_id"));
  // A call that sends the frame leaves it held: the next call by id succeeds.
  ASSERT_TRUE(stub_->GroundSubtask(Context().get(), BlockIntoBowl(Scene(), "red"), &response).ok());
  status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
}

TEST_F(GroundingServiceTest, AnObservationIdNamesTheContent) {
  const common::v1::Observation frame = BlockIntoBowl(Scene(), "red").observation();
  EXPECT_EQ(ObservationIdOf(frame), ObservationIdOf(common::v1::Observation(frame)));
  EXPECT_EQ(ObservationIdOf(frame).size(), 33u);
  common::v1::Observation changed = frame;
  (*changed.mutable_color()->mutable_data())[1000] ^= 1;
  EXPECT_NE(ObservationIdOf(changed), ObservationIdOf(frame));
  changed = frame;
  changed.mutable_capture_time()->set_nanos(frame.capture_time().nanos() + 1);
  EXPECT_NE(ObservationIdOf(changed), ObservationIdOf(frame));
  changed = frame;
  changed.set_world_id("another world");
  EXPECT_NE(ObservationIdOf(changed), ObservationIdOf(frame));
}

// Issue 15: the grasp follows the request's end effector (the cell's, from the arm gateway) with no setting
// of the grounding service's own: a gripper closes across an L (its tool between the two contacts, x along
// the closing line), a suction cup takes the L's most interior point, as a request that names no tool does.
common::v1::EndEffector SimGripper() {
  common::v1::EndEffector gripper;  // deploy/cells/sim_gripper.yaml
  gripper.set_type(common::v1::END_EFFECTOR_TYPE_PARALLEL_GRIPPER);
  gripper.set_stroke_m(0.07);
  gripper.set_finger_length_m(0.04);
  gripper.set_finger_width_m(0.02);
  gripper.set_finger_thickness_m(0.008);
  gripper.set_grasp_depth_m(0.015);
  return gripper;
}

v1::GroundSubtaskRequest LetterIntoZone(const Observation& obs) {
  v1::GroundSubtaskRequest request;
  *request.mutable_observation() = Encode(obs);
  *request.mutable_workspace() = WorkspaceToProto(testing::DefaultCellWorkspace());
  request.mutable_subtask()->set_id("s1");
  request.mutable_subtask()->mutable_pick()->set_category(common::v1::OBJECT_CATEGORY_LETTER);
  request.mutable_subtask()->mutable_pick()->set_label("L");
  request.mutable_subtask()->mutable_target()->set_category(common::v1::OBJECT_CATEGORY_ZONE);
  request.mutable_subtask()->mutable_target()->set_color("green");
  return request;
}

Observation LetterScene() {
  testing::SyntheticScene scene;
  scene.AddLetter("red", "L", 0.30, 0.15, 0.4).AddZone("green", 0.32, -0.22, 0.0);
  return scene.Render();
}

TEST_F(GroundingServiceTest, TheGraspFollowsTheRequestsEndEffector) {
  Ready();
  const v1::GroundSubtaskRequest unnamed = LetterIntoZone(LetterScene());
  v1::GroundSubtaskRequest suction = unnamed;
  suction.mutable_end_effector()->set_type(common::v1::END_EFFECTOR_TYPE_SUCTION);
  v1::GroundSubtaskRequest gripper = unnamed;
  *gripper.mutable_end_effector() = SimGripper();
  v1::GroundSubtaskResponse by_default, by_cup, by_fingers;
  grpc::Status status = stub_->GroundSubtask(Context().get(), unnamed, &by_default);
  ASSERT_TRUE(status.ok()) << status.error_message();
  status = stub_->GroundSubtask(Context().get(), suction, &by_cup);
  ASSERT_TRUE(status.ok()) << status.error_message();
  status = stub_->GroundSubtask(Context().get(), gripper, &by_fingers);
  ASSERT_TRUE(status.ok()) << status.error_message();

  // Suction, named or not, is the same grasp (this service's default: classical.gripper.enabled false).
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(by_default.action(), by_cup.action()));
  // The gripper's grasp is the one a grounder with gripper grasps configured on chooses for this geometry.
  ClassicalConfig forced;
  forced.gripper_grasps = true;
  auto configured = ClassicalGrounder::Create(forced);
  ASSERT_TRUE(configured.ok()) << configured.status();
  absl::StatusOr<Observation> obs = ObservationFromProto(unnamed.observation(), "observation");
  ASSERT_TRUE(obs.ok()) << obs.status();
  absl::StatusOr<GroundSubtaskRequest> plain =
      GroundSubtaskFromProto(unnamed, *obs, testing::DefaultCellWorkspace(), absl::InfiniteFuture());
  ASSERT_TRUE(plain.ok()) << plain.status();
  absl::StatusOr<GroundingResult> expected = (*configured)->GroundSubtask(*plain);
  ASSERT_TRUE(expected.ok()) << expected.status();
  const common::v1::GroundedAction& fingers = by_fingers.action();
  EXPECT_NEAR(fingers.pick_pose().position_m().x(), expected->pick.position_m.x(), 1e-9);
  EXPECT_NEAR(fingers.pick_pose().position_m().y(), expected->pick.position_m.y(), 1e-9);
  EXPECT_NEAR(fingers.object_size_x_m(), expected->object_size_x_m, 1e-9);
  // ... and not the cup's: the width between the contacts fits the stroke and differs from the footprint's
  // own x, or the tool stands elsewhere.
  EXPECT_LT(fingers.object_size_x_m(), 0.07);
  const double moved =
      std::hypot(fingers.pick_pose().position_m().x() - by_cup.action().pick_pose().position_m().x(),
                 fingers.pick_pose().position_m().y() - by_cup.action().pick_pose().position_m().y());
  EXPECT_TRUE(moved > 0.002 ||
              std::abs(fingers.object_size_x_m() - by_cup.action().object_size_x_m()) > 0.002)
      << "the gripper grasp is the suction grasp: moved " << moved;
}

TEST_F(GroundingServiceTest, ABadEndEffectorIsInvalidArgumentNamingTheField) {
  Ready();
  v1::GroundSubtaskRequest request = LetterIntoZone(LetterScene());
  v1::GroundSubtaskResponse response;
  *request.mutable_end_effector() = SimGripper();
  request.mutable_end_effector()->set_stroke_m(0.0);
  grpc::Status status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("end_effector.stroke_m"));
  request.mutable_end_effector()->set_stroke_m(0.3);  // Positive, but wider than any gripper planned for.
  status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("end_effector.stroke_m"));
  request.mutable_end_effector()->set_type(static_cast<common::v1::EndEffectorType>(9));
  status = stub_->GroundSubtask(Context().get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("end_effector.type"));
}

// With gripper grasps forced on (classical.gripper.enabled, for clients that name no tool), a request from a
// suction cell is refused naming the setting, never answered with a grasp between two absent fingers.
TEST(GroundingServiceEndEffectorTest,
     ASuctionCellWhileGripperGraspsAreForcedOnIsFailedPreconditionNamingTheSetting) {
  ClassicalConfig forced;
  forced.gripper_grasps = true;
  GroundingServiceImpl service;
  service.SetGrounder(std::shared_ptr<const Grounder>(ClassicalGrounder::Create(forced).value()));
  v1::GroundSubtaskRequest request = LetterIntoZone(LetterScene());
  request.mutable_end_effector()->set_type(common::v1::END_EFFECTOR_TYPE_SUCTION);
  v1::GroundSubtaskResponse response;
  grpc::ServerContext context;
  const grpc::Status status = service.GroundSubtask(&context, &request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(status.error_message(), HasSubstr("classical.gripper.enabled"));
  // The cell's gripper, or no tool named, is grounded.
  *request.mutable_end_effector() = SimGripper();
  EXPECT_TRUE(service.GroundSubtask(&context, &request, &response).ok());
  request.clear_end_effector();
  EXPECT_TRUE(service.GroundSubtask(&context, &request, &response).ok());
}

TEST(GroundingServiceOptionsTest, WithTheStoreOffDescribeGivesNoIdAndIdsAreRefused) {
  GroundingServiceOptions options;
  options.observation_store_capacity = 0;
  GroundingServiceImpl service(options);
  service.SetGrounder(std::shared_ptr<const Grounder>(ClassicalGrounder::Create().value()));
  testing::SyntheticScene scene;
  scene.AddBlock("red", 0.25, 0.20, 0.3);
  v1::DescribeSceneRequest describe;
  *describe.mutable_observation() = Encode(scene.Render());
  *describe.mutable_workspace() = WorkspaceToProto(testing::DefaultCellWorkspace());
  v1::DescribeSceneResponse described;
  grpc::ServerContext context;
  ASSERT_TRUE(service.DescribeScene(&context, &describe, &described).ok());
  EXPECT_TRUE(described.observation_id().empty());
  v1::GroundSubtaskRequest ground;
  ground.set_observation_id(ObservationIdOf(describe.observation()));
  v1::GroundSubtaskResponse response;
  EXPECT_EQ(service.GroundSubtask(&context, &ground, &response).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

}  // namespace
}  // namespace exs2d::grounding
