// The oracle grounder against the real arm gateway service (sim backend, MuJoCo world) on loopback port 0:
// it reads a reset world's ground truth, so its scene carries the episode's objects and ids and its pick and
// place are the scripted demonstrator's; an observation without a world (a hardware cell) is refused.
#include "services/grounding/backends/oracle/oracle_grounder.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <set>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/cell/cell_config.h"
#include "common/config/config_reader.h"
#include "common/domain_proto/proto_domain.h"
#include "common/server/test/test_certificates.h"
#include "services/arm_gateway/arm_gateway_service.h"
#include "services/arm_gateway/backend_factory.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::grounding {
namespace {

using ::testing::HasSubstr;

// The sim cell's workspace (deploy/cells/sim_default.yaml) as grounding receives it.
WorkspaceBounds Workspace(const cell::CellModel& cell) {
  const cell::WorkspaceConfig& w = cell.config().workspace;
  return {w.x_min_m, w.x_max_m, w.y_min_m, w.y_max_m, 0.0, 0.3};
}

// The oracle reads no pixel: a tiny valid observation that names the world is enough.
Observation ObservationOf(const std::string& world_id) {
  Observation o;
  o.color_rgb8 = cv::Mat(8, 8, CV_8UC3, cv::Scalar(64, 64, 64));
  o.depth_m = cv::Mat(8, 8, CV_32FC1, cv::Scalar(1.0));
  o.intrinsics = {8, 8, 10.0, 10.0, 4.0, 4.0, 0.01, 10.0};
  o.world_id = world_id;
  return o;
}

class OracleGrounderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    auto model = cell::CellModel::Create(*config);
    ASSERT_TRUE(model.ok()) << model.status();
    cell_ = std::move(*model);
    auto validator = arm_gateway::TrajectoryValidator::Create(cell_);
    ASSERT_TRUE(validator.ok());
    arm_gateway::BackendSettings settings;
    settings.backend = "sim";
    auto backends = arm_gateway::MakeCellBackends(cell_, settings);
    ASSERT_TRUE(backends.ok()) << backends.status();
    service_ = std::make_unique<arm_gateway::ArmGatewayServiceImpl>(
        cell_, std::move(backends->default_world), std::move(backends->factory), std::move(*validator),
        arm_gateway::GatewayOptions());
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", ServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_GT(port, 0);
    address_ = absl::StrCat("127.0.0.1:", port);
    stub_ = arm::v1::ArmGatewayService::NewStub(grpc::CreateChannel(address_, ChannelCredentials()));
    auto grounder = OracleGrounder::Create(Config());
    ASSERT_TRUE(grounder.ok()) << grounder.status();
    grounder_ = std::move(*grounder);
  }
  void TearDown() override { server_->Shutdown(); }

  // Plaintext here; the TLS fixture below overrides these three.
  virtual std::shared_ptr<grpc::ServerCredentials> ServerCredentials() {
    return grpc::InsecureServerCredentials();
  }
  virtual std::shared_ptr<grpc::ChannelCredentials> ChannelCredentials() {
    return grpc::InsecureChannelCredentials();
  }
  virtual OracleConfig Config() {
    OracleConfig oracle;
    oracle.arm_gateway_target = address_;
    return oracle;
  }

  // Creates a world reset to (family, seed, eval split); returns its id and fills the ground truth.
  std::string Reset(const std::string& family, uint64_t seed, std::vector<domain::Subtask>* truth) {
    grpc::ClientContext create_context;
    arm::v1::CreateWorldRequest create;
    arm::v1::CreateWorldResponse created;
    EXPECT_TRUE(stub_->CreateWorld(&create_context, create, &created).ok());
    grpc::ClientContext reset_context;
    arm::v1::ResetWorldRequest reset;
    reset.set_world_id(created.world_id());
    reset.set_family(family);
    reset.set_seed(seed);
    reset.set_split(arm::v1::TASK_SPLIT_EVAL);
    arm::v1::ResetWorldResponse response;
    const grpc::Status status = stub_->ResetWorld(&reset_context, reset, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    auto parsed = domain::FromProto(response.ground_truth(), "ground_truth");
    EXPECT_TRUE(parsed.ok()) << parsed.status();
    if (parsed.ok()) *truth = *parsed;
    return created.world_id();
  }

  GroundSubtaskRequest Request(const std::string& world_id, const domain::Subtask& subtask) const {
    GroundSubtaskRequest request;
    request.observation = ObservationOf(world_id);
    request.workspace = Workspace(*cell_);
    request.subtask = subtask;
    request.instruction = "test";
    request.deadline = absl::Now() + absl::Seconds(10);
    return request;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<arm_gateway::ArmGatewayServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  std::unique_ptr<arm::v1::ArmGatewayService::Stub> stub_;
  std::unique_ptr<OracleGrounder> grounder_;
};

TEST_F(OracleGrounderTest, DescribeSceneListsTheEpisodesObjectsWithTheirIdsAndGridSizedMasks) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 3, &truth);
  ASSERT_FALSE(truth.empty());
  auto scene = grounder_->DescribeScene(ObservationOf(world), Workspace(*cell_), absl::Now() + absl::Seconds(10));
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->masks.size(), scene->scene.objects.size());
  auto grid = HeightmapGeometry::Create(Workspace(*cell_), grounder_->pixel_size_m());
  ASSERT_TRUE(grid.ok());
  std::set<std::string> ids;
  for (size_t i = 0; i < scene->scene.objects.size(); ++i) {
    const domain::SceneObject& o = scene->scene.objects[i];
    ids.insert(o.id);
    EXPECT_EQ(scene->masks[i].size(), grid->size()) << o.id;
    const cv::Point centre = grid->WorldToPixel(o.pose.x_m, o.pose.y_m);
    ASSERT_TRUE(grid->Contains(centre)) << o.id;
    EXPECT_EQ(scene->masks[i].at<uint8_t>(centre), 255) << o.id << ": the mask covers the object's centre";
  }
  for (const domain::Subtask& s : truth) {
    EXPECT_TRUE(ids.count(s.pick.object_id)) << s.pick.object_id;
    EXPECT_TRUE(ids.count(s.target.object_id)) << s.target.object_id;
  }
}

// Issue 15: the oracle's bowls are the sim's bowl, a floor and walls (its true geometry), not solid boxes;
// blocks stay solid.
TEST_F(OracleGrounderTest, DescribedBowlsCarryTheSimsBowlOpening) {
  namespace tasks = ::exs2d::sim::tasks;
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 3, &truth);
  auto scene =
      grounder_->DescribeScene(ObservationOf(world), Workspace(*cell_), absl::Now() + absl::Seconds(10));
  ASSERT_TRUE(scene.ok()) << scene.status();
  int bowls = 0;
  for (const domain::SceneObject& o : scene->scene.objects) {
    if (o.category != domain::ObjectCategory::kBowl) {
      EXPECT_FALSE(o.opening.has_value()) << o.id;
      continue;
    }
    ++bowls;
    ASSERT_TRUE(o.opening.has_value())
        << o.id << " " << o.size_x_m << " x " << o.size_y_m << " x " << o.size_z_m;
    EXPECT_DOUBLE_EQ(o.opening->wall_thickness_m, tasks::kBowlWallThicknessM) << o.id;
    EXPECT_DOUBLE_EQ(o.opening->floor_height_m, tasks::kBowlFloorThicknessM) << o.id;
    // An octagon 12 cm across its flats: sides of 4.97 cm, so 3.51 cm cut off each side at each corner.
    EXPECT_NEAR(o.opening->corner_cut_m, 0.0351, 0.0002) << o.id;
    EXPECT_TRUE(domain::ValidateOpening(o, "scene").ok()) << o.id;
  }
  EXPECT_GT(bowls, 0);
}

TEST_F(OracleGrounderTest, GroundSubtaskReturnsTheScriptedDemonstratorsPickAndPlace) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("stack-blocks-in-zone", 5, &truth);
  ASSERT_FALSE(truth.empty());
  // The same episode generated here, for the demonstrator's own answer.
  auto family = sim::tasks::CreateTaskFamily("stack-blocks-in-zone");
  ASSERT_TRUE(family.ok());
  const cell::WorkspaceConfig& w = cell_->config().workspace;
  sim::tasks::GenerateOptions options;
  options.seed = 5;
  options.split = sim::tasks::Split::kEval;
  options.workspace = {w.x_min_m, w.x_max_m, w.y_min_m, w.y_max_m};
  auto episode = (*family)->Generate(options);
  ASSERT_TRUE(episode.ok());
  auto expected = sim::tasks::OracleActionFor(*episode, truth.front().id, sim::tasks::InitialPoses(*episode));
  ASSERT_TRUE(expected.ok()) << expected.status();

  auto result = grounder_->GroundSubtask(Request(world, truth.front()));
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->pick_object_id, truth.front().pick.object_id);
  EXPECT_EQ(result->place_object_id, truth.front().target.object_id);
  // Physics settles objects by a fraction of a millimetre after the reset.
  EXPECT_LT((result->pick.position_m - expected->pick_position_m).norm(), 0.003);
  EXPECT_LT((result->place.position_m - expected->place_position_m).norm(), 0.003);
  EXPECT_DOUBLE_EQ(result->confidence, 1.0);
  EXPECT_GT(result->object_height_m, 0.01);
  EXPECT_GT(result->object_size_x_m, 0.01);
  EXPECT_FALSE(result->pick_mask.empty());
}

TEST_F(OracleGrounderTest, AGeneratedSubtaskWithoutIdsIsMatchedByCategoryAndColour) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 4, &truth);
  ASSERT_FALSE(truth.empty());
  domain::Subtask generated = truth.back();
  generated.id = "g1";
  generated.pick.object_id.clear();
  generated.target.object_id.clear();
  auto by_ref = grounder_->GroundSubtask(Request(world, generated));
  ASSERT_TRUE(by_ref.ok()) << by_ref.status();
  // Some ground-truth subtask with the same colour and categories is answered (several may fit).
  const domain::Subtask* answered = nullptr;
  for (const domain::Subtask& t : truth) {
    if (t.pick.object_id == by_ref->pick_object_id) answered = &t;
  }
  ASSERT_NE(answered, nullptr) << by_ref->pick_object_id;
  EXPECT_EQ(answered->pick.color, generated.pick.color);
  EXPECT_EQ(answered->pick.category, generated.pick.category);
  EXPECT_EQ(answered->target.category, generated.target.category);
  EXPECT_EQ(by_ref->place_object_id, answered->target.object_id);
}

TEST_F(OracleGrounderTest, AnObjectNoGroundTruthSubtaskPicksIsNotFound) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 3, &truth);
  domain::Subtask wrong = truth.front();
  wrong.pick.object_id = "no_such_object";
  wrong.pick.color = "no_such_colour";
  auto result = grounder_->GroundSubtask(Request(world, wrong));
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound) << result.status();
  EXPECT_THAT(result.status().message(), HasSubstr("no_such_object"));
}

TEST_F(OracleGrounderTest, AnObservationWithoutAWorldIsRefusedAsNotSimulated) {
  std::vector<domain::Subtask> truth;
  Reset("blocks-in-bowls", 3, &truth);
  auto result = grounder_->GroundSubtask(Request("", truth.front()));
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition) << result.status();
  EXPECT_THAT(result.status().message(), HasSubstr("world_id"));
  auto scene = grounder_->DescribeScene(ObservationOf(""), Workspace(*cell_), absl::Now() + absl::Seconds(5));
  EXPECT_EQ(scene.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(OracleGrounderTest, AWorldNeverResetHasNoGroundTruth) {
  grpc::ClientContext context;
  arm::v1::CreateWorldRequest create;
  arm::v1::CreateWorldResponse created;
  ASSERT_TRUE(stub_->CreateWorld(&context, create, &created).ok());
  auto scene = grounder_->DescribeScene(ObservationOf(created.world_id()), Workspace(*cell_),
                                        absl::Now() + absl::Seconds(5));
  EXPECT_EQ(scene.status().code(), absl::StatusCode::kFailedPrecondition) << scene.status();
  EXPECT_THAT(scene.status().message(), HasSubstr("ResetWorld"));
}

TEST_F(OracleGrounderTest, AnUnknownWorldIsNotFound) {
  std::vector<domain::Subtask> truth;
  Reset("blocks-in-bowls", 3, &truth);
  auto result = grounder_->GroundSubtask(Request("no-such-world", truth.front()));
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound) << result.status();
}

TEST_F(OracleGrounderTest, BadInputAndExpiredDeadlinesGetTheirCodes) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 3, &truth);
  GroundSubtaskRequest empty_pick = Request(world, truth.front());
  empty_pick.subtask.pick = domain::ObjectRef();
  EXPECT_EQ(grounder_->GroundSubtask(empty_pick).status().code(), absl::StatusCode::kInvalidArgument);
  GroundSubtaskRequest bad_workspace = Request(world, truth.front());
  bad_workspace.workspace.x_max_m = bad_workspace.workspace.x_min_m;
  EXPECT_EQ(grounder_->GroundSubtask(bad_workspace).status().code(), absl::StatusCode::kInvalidArgument);
  GroundSubtaskRequest late = Request(world, truth.front());
  late.deadline = absl::Now() - absl::Seconds(1);
  EXPECT_EQ(grounder_->GroundSubtask(late).status().code(), absl::StatusCode::kDeadlineExceeded);
}

TEST_F(OracleGrounderTest, DetectAndSegmentFindTheQueriedGroundTruthObject) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 3, &truth);
  const std::string query = absl::StrCat(truth.front().pick.color, " block");
  auto detections = grounder_->Detect(ObservationOf(world), Workspace(*cell_), {query}, absl::Now() + absl::Seconds(5));
  ASSERT_TRUE(detections.ok()) << detections.status();
  ASSERT_FALSE(detections->empty());
  bool found = false;
  for (const Detection& d : *detections) found = found || d.object_id == truth.front().pick.object_id;
  EXPECT_TRUE(found) << query;
  auto segment = grounder_->Segment(ObservationOf(world), Workspace(*cell_), detections->front().box_px,
                                    absl::Now() + absl::Seconds(5));
  ASSERT_TRUE(segment.ok()) << segment.status();
  EXPECT_EQ(segment->object_id, detections->front().object_id);
}

// The same gateway behind TLS (a throw-away CA, server certificate for 127.0.0.1): the oracle reaches it
// with oracle.tls, and a plaintext oracle does not.
class OracleGrounderTlsTest : public OracleGrounderTest {
 protected:
  void SetUp() override {
    auto certificates = testing::MakeTestCertificates(::testing::TempDir() + "/oracle_tls");
    ASSERT_TRUE(certificates.ok()) << certificates.status();
    certificates_ = *certificates;
    OracleGrounderTest::SetUp();
  }
  std::shared_ptr<grpc::ServerCredentials> ServerCredentials() override {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({*testing::ReadTextFile(certificates_.server_key),
                                      *testing::ReadTextFile(certificates_.server_cert)});
    return grpc::SslServerCredentials(ssl);
  }
  std::shared_ptr<grpc::ChannelCredentials> ChannelCredentials() override {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = *testing::ReadTextFile(certificates_.ca_cert);
    return grpc::SslCredentials(ssl);
  }
  OracleConfig Config() override {
    OracleConfig oracle = OracleGrounderTest::Config();
    oracle.tls.enabled = true;
    oracle.tls.ca_file = certificates_.ca_cert;
    return oracle;
  }
  testing::TestCertificates certificates_;
};

TEST_F(OracleGrounderTlsTest, TheOracleReadsGroundTruthOverTlsAndAPlaintextOracleCannot) {
  std::vector<domain::Subtask> truth;
  const std::string world = Reset("blocks-in-bowls", 1000, &truth);
  ASSERT_FALSE(truth.empty());
  auto answer = grounder_->GroundSubtask(Request(world, truth.front()));
  ASSERT_TRUE(answer.ok()) << answer.status();

  OracleConfig plaintext = OracleGrounderTest::Config();
  auto unsecured = OracleGrounder::Create(plaintext);
  ASSERT_TRUE(unsecured.ok()) << unsecured.status();
  GroundSubtaskRequest request = Request(world, truth.front());
  request.deadline = absl::Now() + absl::Seconds(2);
  auto refused = (*unsecured)->GroundSubtask(request);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().code(),
              ::testing::AnyOf(absl::StatusCode::kUnavailable, absl::StatusCode::kDeadlineExceeded));
}

TEST(OracleConfigTest, TheGatewayChannelsTlsAndTokenAreReadAndUnusableFilesNameTheOracleSection) {
  auto reader = ConfigReader::FromYamlString(
      "oracle:\n  arm_gateway_target: 127.0.0.1:1\n  tls: {enabled: true, ca_file: /nonexistent/ca.crt, "
      "server_name: gateway}\n  token_file: /nonexistent/token\n",
      "grounding", [](const std::string&) { return absl::optional<std::string>(); });
  ASSERT_TRUE(reader.ok()) << reader.status();
  OracleConfig config;
  ASSERT_TRUE(ReadOracleConfig(*reader, config).ok());
  EXPECT_TRUE(config.tls.enabled);
  EXPECT_EQ(config.tls.ca_file, "/nonexistent/ca.crt");
  EXPECT_EQ(config.tls.server_name, "gateway");
  EXPECT_EQ(config.token_file, "/nonexistent/token");
  auto grounder = OracleGrounder::Create(config);
  EXPECT_EQ(grounder.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(grounder.status().message(), HasSubstr("oracle: "));

  auto bad = ConfigReader::FromYamlString("oracle:\n  tls: {enabled: maybe}\n", "grounding",
                                          [](const std::string&) { return absl::optional<std::string>(); });
  ASSERT_TRUE(bad.ok());
  OracleConfig unread;
  const absl::Status status = ReadOracleConfig(*bad, unread);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("oracle.tls.enabled"));
}

TEST(OracleGrounderCreateTest, AMissingGatewayTargetIsAnInvalidArgumentNamingTheKey) {
  auto grounder = OracleGrounder::Create(OracleConfig());
  EXPECT_EQ(grounder.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(grounder.status().message(), HasSubstr("oracle.arm_gateway_target"));
}

}  // namespace
}  // namespace exs2d::grounding
