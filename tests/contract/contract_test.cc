// Starts every service binary on a free loopback port and runs the contract suite against it — the arm
// gateway once per backend: fake, sim, and elephant (two fake Pro 630 controllers speaking the real TCP
// protocol on loopback, a one-frame replayed camera session); also checks that every JSON request fixture
// parses with the protobuf JSON mapping and round-trips.
#include <dirent.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "exs2d/arm/v1/arm_gateway.pb.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "exs2d/grounding/v1/grounding.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"
#include "exs2d/subtask/v1/subtask_generator.pb.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/camera/session_folder.h"
#include "tests/contract/contract_checks.h"
#include "tests/support/service_process.h"

namespace exs2d::contract {
namespace {

struct ServiceUnderTest {
  std::string name;  // The test's name: the binary, and the backend where one binary has several.
  std::string binary;
  std::string service;
  std::vector<std::string> args;
  std::vector<std::string> env;
};

// Starts the binary, runs every check of its service, and stops it with SIGTERM (it must exit 0).
void ExpectServiceHonoursItsContract(const ServiceUnderTest& param) {
  testing::ServiceProcessOptions options;
  options.binary = testing::BinaryPath(param.binary);
  options.args = param.args;
  options.env = param.env;
  auto process = testing::ServiceProcess::Start(options);
  ASSERT_TRUE(process.ok()) << process.status();
  auto channel = grpc::CreateChannel((*process)->address(), grpc::InsecureChannelCredentials());
  ASSERT_TRUE(channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10)));
  ContractOptions contract;
  contract.service = param.service;
  // Health may lag the listening line while the backend loads: the suite's health check tolerates no lag, so
  // wait for SERVING first (bounded).
  std::vector<CheckResult> results;
  for (int attempt = 0; attempt < 100; ++attempt) {
    results = RunContractChecks(channel, contract);
    if (results.front().passed) break;
    absl::SleepFor(absl::Milliseconds(100));
  }
  for (const CheckResult& result : results) {
    EXPECT_TRUE(result.passed) << result.name << ": " << result.detail << "\nserver log:\n"
                               << (*process)->log_tail();
  }
  // Graceful shutdown on SIGTERM: exits 0.
  auto exit_status = (*process)->Terminate();
  ASSERT_TRUE(exit_status.ok()) << exit_status.status();
  EXPECT_TRUE(WIFEXITED(*exit_status) && WEXITSTATUS(*exit_status) == 0) << "exit status " << *exit_status;
}

class ContractTest : public ::testing::TestWithParam<ServiceUnderTest> {};

TEST_P(ContractTest, ServiceHonoursItsContract) { ExpectServiceHonoursItsContract(GetParam()); }

std::vector<ServiceUnderTest> Services() {
  return {
      {"exs2d_arm_gateway",
       "exs2d_arm_gateway",
       "exs2d.arm.v1.ArmGatewayService",
       {"--config", testing::SourcePath("services/arm_gateway/config.yaml")},
       {"EXS2D_ARM_GATEWAY_BACKEND=fake"}},
      {"exs2d_arm_gateway_sim",
       "exs2d_arm_gateway",
       "exs2d.arm.v1.ArmGatewayService",
       {"--config", testing::SourcePath("services/arm_gateway/config.yaml")},
       {"EXS2D_ARM_GATEWAY_BACKEND=sim"}},
      {"exs2d_grounding",
       "exs2d_grounding",
       "exs2d.grounding.v1.GroundingService",
       {"--config", testing::SourcePath("services/grounding/config.yaml")},
       {}},
      {"exs2d_subtask_generator",
       "exs2d_subtask_generator",
       "exs2d.subtask.v1.SubtaskService",
       {"--config", testing::SourcePath("services/subtask_generator/config.yaml")},
       {}},
      {"exs2d_coordinator",
       "exs2d_coordinator",
       "exs2d.coordination.v1.CoordinationService",
       {"--config", testing::SourcePath("services/coordinator/config.yaml")},
       {}},
      {"exs2d_orchestrator",
       "exs2d_orchestrator",
       "exs2d.orchestrator.v1.OrchestratorService",
       {"--config", testing::SourcePath("services/orchestrator/config.yaml")},
       {"EXS2D_ORCHESTRATOR_STORE_PATH=:memory:"}},
  };
}

INSTANTIATE_TEST_SUITE_P(AllServices, ContractTest, ::testing::ValuesIn(Services()),
                         [](const auto& info) { return info.param.name; });

// The arm checks against the elephant backend: deploy/cells/pro630_lab.yaml with its two controllers played
// by fake Pro 630 controllers on loopback and its camera by a replayed one-frame session (what
// tests/integration/hardware_dry_run does for the whole loop). The checks never move an arm.
TEST(ElephantContractTest, ArmGatewayOnTheElephantBackendHonoursItsContract) {
  namespace fake = ::exs2d::arm_gateway::elephant::testing;
  const std::filesystem::path folder =
      std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_contract_elephant_", getpid());
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  std::vector<std::unique_ptr<fake::FakePro630Controller>> controllers;
  for (const fake::Joints6Deg& angles :
       {fake::Joints6Deg{90, -130, 120, -80, -90, 0}, fake::Joints6Deg{-90, -130, 120, -80, -90, 0}}) {
    fake::FakePro630Options options;
    options.initial_angles_deg = angles;
    absl::StatusOr<std::unique_ptr<fake::FakePro630Controller>> controller =
        fake::FakePro630Controller::Create(options);
    ASSERT_TRUE(controller.ok()) << controller.status();
    controllers.push_back(std::move(*controller));
  }
  arm_gateway::CapturedFrame frame;  // pro630_lab.yaml's camera: a grey table 0.9 m away.
  frame.intrinsics = {640, 480, 450.0, 450.0, 320.0, 240.0, 0.01, 10.0};
  const geometry::CameraIntrinsics& k = frame.intrinsics;
  frame.color_rgb8 = cv::Mat(k.height_px, k.width_px, CV_8UC3, cv::Scalar(128, 128, 128));
  frame.depth_m = cv::Mat(k.height_px, k.width_px, CV_32FC1, cv::Scalar(0.9));
  frame.capture_time = absl::Now();
  auto writer = arm_gateway::camera::SessionWriter::Create((folder / "session").string());
  ASSERT_TRUE(writer.ok()) << writer.status();
  ASSERT_TRUE((*writer)->Append(frame).ok());

  std::ifstream lab(testing::SourcePath("deploy/cells/pro630_lab.yaml"));
  std::stringstream text;
  text << lab.rdbuf();
  std::string cell = text.str();
  const size_t driver = cell.find("\n  driver:");
  ASSERT_NE(driver, std::string::npos) << "pro630_lab.yaml has a camera.driver block to replace";
  ASSERT_NE(cell.find("port: 5001"), std::string::npos);
  ASSERT_NE(cell.find("port: 5002"), std::string::npos);
  const std::string robots = std::filesystem::absolute(testing::SourcePath("deploy/robots")).string() + "/";
  cell = absl::StrReplaceAll(cell.substr(0, driver + 1),
                             {{"port: 5001", absl::StrCat("port: ", controllers[0]->port())},
                              {"port: 5002", absl::StrCat("port: ", controllers[1]->port())},
                              {"../robots/", robots}});
  absl::StrAppend(&cell, "  driver:\n    type: replay\n    folder: ", (folder / "session").string(),
                  "\n    loop: true\n");
  const std::string cell_path = (folder / "lab_cell.yaml").string();
  std::ofstream(cell_path) << cell;

  ExpectServiceHonoursItsContract(
      {"exs2d_arm_gateway_elephant",
       "exs2d_arm_gateway",
       "exs2d.arm.v1.ArmGatewayService",
       {"--config", testing::SourcePath("services/arm_gateway/config.yaml")},
       {"EXS2D_ARM_GATEWAY_BACKEND=elephant", absl::StrCat("EXS2D_ARM_GATEWAY_CELL=", cell_path),
        "EXS2D_ARM_GATEWAY_ELEPHANT_POLL_INTERVAL_S=0.005"}});
  std::filesystem::remove_all(folder);
}

// ---- JSON fixtures -----------------------------------------------------------------------------------------

std::vector<std::string> ListJson(const std::string& dir) {
  std::vector<std::string> files;
  DIR* handle = opendir(dir.c_str());
  if (handle == nullptr) return files;
  while (dirent* entry = readdir(handle)) {
    std::string name = entry->d_name;
    if (name.size() > 5 && name.substr(name.size() - 5) == ".json") files.push_back(dir + "/" + name);
  }
  closedir(handle);
  return files;
}

TEST(ContractFixturesTest, EveryRequestMessageHasAFixtureThatRoundTrips) {
  const std::string root = testing::SourcePath("tests/contract/fixtures");
  const google::protobuf::DescriptorPool* pool = google::protobuf::DescriptorPool::generated_pool();
  std::set<std::string> covered;
  for (const char* domain : {"arm", "grounding", "subtask", "coordination", "orchestrator"}) {
    for (const std::string& path : ListJson(root + "/" + domain)) {
      const std::string file = path.substr(path.rfind('/') + 1);
      const std::string message_name = file.substr(0, file.size() - 5);
      const google::protobuf::Descriptor* descriptor = pool->FindMessageTypeByName(message_name);
      ASSERT_NE(descriptor, nullptr) << path << ": no message " << message_name;
      std::ifstream in(path);
      std::stringstream text;
      text << in.rdbuf();
      std::unique_ptr<google::protobuf::Message> message(
          google::protobuf::MessageFactory::generated_factory()->GetPrototype(descriptor)->New());
      auto parsed = google::protobuf::util::JsonStringToMessage(text.str(), message.get());
      ASSERT_TRUE(parsed.ok()) << path << ": " << parsed.ToString();
      std::string json;
      ASSERT_TRUE(google::protobuf::util::MessageToJsonString(*message, &json).ok());
      std::unique_ptr<google::protobuf::Message> again(message->New());
      ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, again.get()).ok());
      EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*message, *again)) << path;
      EXPECT_GT(message->ByteSizeLong(), 0u) << path << " is empty: a fixture should exercise fields";
      covered.insert(message_name);
    }
  }
  // Every request message of every service has a fixture.
  for (const char* service : {"exs2d.arm.v1.ArmGatewayService", "exs2d.grounding.v1.GroundingService",
                              "exs2d.subtask.v1.SubtaskService", "exs2d.coordination.v1.CoordinationService",
                              "exs2d.orchestrator.v1.OrchestratorService"}) {
    const google::protobuf::ServiceDescriptor* descriptor = pool->FindServiceByName(service);
    ASSERT_NE(descriptor, nullptr) << service;
    for (int i = 0; i < descriptor->method_count(); ++i) {
      const std::string input = descriptor->method(i)->input_type()->full_name();
      EXPECT_EQ(covered.count(input), 1u) << "no fixture for " << input;
    }
  }
}

}  // namespace
}  // namespace exs2d::contract
