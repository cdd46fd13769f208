// The hardware dry run (issue 15 points 5 and 7): ExecuteTask on `backend: elephant` — the two Pro 630 arms
// played by two fake controllers speaking the real TCP protocol, the camera by the `replay` driver on a session
// recorded from the simulated cell — through the whole loop (capture, describe, generate, ground, plan, execute,
// re-capture) with the five real service binaries. The cell file is deploy/cells/pro630_lab.yaml with only the
// controller ports and the camera.driver block changed (what docs/deployment.md shows a lab).
//
// The replayed frames never change (no object moves for a fake controller), so the task cannot be verified done:
// it must end with a clear status (SUCCEEDED or FAILED with a reason), never UNIMPLEMENTED, after at least one
// executed round whose motion reached both controllers. The second test freezes one controller mid-round: that
// round is reported per arm (that arm FAULTED "not responding", the other STOPPED), the arm is dropped, and the
// task still ends with a clear status. The third replays a session that runs out of frames: the loop stops with
// the camera's reason.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"
#include "services/arm_gateway/camera/session_folder.h"
#include "tests/integration/lab_cell.h"
#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"
#include "tests/support/service_process.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;
namespace arm = ::exs2d::arm::v1;
namespace fake = ::exs2d::arm_gateway::elephant::testing;

constexpr char kFamily[] = "blocks-in-bowls";
constexpr uint64_t kSeed = 5;

class HardwareDryRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_dry_run_", getpid(), "_",
                                                                      ::testing::UnitTest::GetInstance()->random_seed());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
    RecordSimulatedSession();
    StartLabCell(/*loop=*/true);
  }

  // Fake controllers at the lab cell's park poses and the cell file on them with the replay camera
  // (lab_cell.h); a second call replaces both.
  void StartLabCell(bool loop) {
    lab_.reset();
    FakeLabCellOptions options;
    options.folder = folder_;
    options.session = folder_ / "session";
    options.loop_replay = loop;
    absl::StatusOr<std::unique_ptr<FakeLabCell>> lab = FakeLabCell::Start(options);
    ASSERT_TRUE(lab.ok()) << lab.status();
    lab_ = std::move(*lab);
  }

  // One frame of the simulated cell (same geometry and camera as the lab cell), written by the recorder the lab
  // uses (camera::SessionWriter, the `record_folder` of any camera).
  void RecordSimulatedSession() {
    absl::StatusOr<cell::CellConfig> cell = cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/sim_default.yaml"));
    ASSERT_TRUE(cell.ok()) << cell.status();
    absl::StatusOr<arm_gateway::sim::SimWorldConfig> config = arm_gateway::sim::SimWorldConfigFromCell(*cell);
    ASSERT_TRUE(config.ok()) << config.status();
    const cell::WorkspaceConfig& w = cell->workspace;
    auto world = arm_gateway::sim::GatewaySimBackend::Create(*config, {w.x_min_m, w.x_max_m, w.y_min_m, w.y_max_m});
    ASSERT_TRUE(world.ok()) << world.status();
    absl::StatusOr<arm_gateway::EpisodeInfo> episode = (*world)->ResetEpisode(kFamily, kSeed, /*eval_split=*/true);
    ASSERT_TRUE(episode.ok()) << episode.status();
    instruction_ = episode->instruction;
    absl::StatusOr<arm_gateway::CapturedFrame> frame = (*world)->Capture();
    ASSERT_TRUE(frame.ok()) << frame.status();
    auto writer = arm_gateway::camera::SessionWriter::Create((folder_ / "session").string());
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->Append(*frame).ok());
  }

  absl::StatusOr<std::unique_ptr<ServiceStack>> StartStack() {
    ServiceStackOptions options;
    options.arm_backend = "elephant";
    options.arm_gateway_env = {absl::StrCat("EXS2D_ARM_GATEWAY_CELL=", lab_->cell_path()),
                               "EXS2D_ARM_GATEWAY_ELEPHANT_POLL_INTERVAL_S=0.005",
                               "EXS2D_ARM_GATEWAY_ELEPHANT_LIVENESS_TIMEOUT_S=0.3"};
    // A camera that stops is retried for 1 s here (20 s as shipped) before the task fails on it.
    options.orchestrator_env = {"EXS2D_ORCHESTRATOR_CELL_SIMULATED=false",
                                "EXS2D_ORCHESTRATOR_LOOP_DEPENDENCY_OUTAGE_LIMIT_S=1"};
    return ServiceStack::Start(options);
  }

  v1::ExecuteTaskRequest Request() const {
    v1::ExecuteTaskRequest request;
    request.set_instruction(instruction_);
    request.mutable_options()->set_mode(v1::EXECUTION_MODE_DUAL);
    request.mutable_options()->set_deadline_s(kSimTaskDeadlineS);
    return request;
  }

  std::filesystem::path folder_;
  std::string instruction_;
  std::unique_ptr<FakeLabCell> lab_;
};

int CountSetAngles(const fake::FakePro630Controller& controller) {
  int count = 0;
  for (const fake::RecordedCommand& command : controller.commands()) count += command.name == "set_angles";
  return count;
}

std::string Everything(const TaskRun& run) {
  std::string out;
  for (const v1::TaskEvent& event : run.events) absl::StrAppend(&out, event.ShortDebugString(), "\n");
  return out;
}

TEST_F(HardwareDryRunTest, ExecuteTaskRunsTheWholeLoopOnFakeControllersAndTheReplayCamera) {
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = StartStack();
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;

  const TaskRun run = ExecuteTask(stack.orchestrator(), Request(), kSimTaskClientTimeout);
  EXPECT_TRUE(run.stream_status.ok()) << run.stream_status.error_message() << stack.LogTails();
  EXPECT_EQ(StreamViolations(run), "");
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack.LogTails();
  const std::string events = Everything(run);
  EXPECT_EQ(events.find("UNIMPLEMENTED"), std::string::npos) << events;
  EXPECT_EQ(events.find("no camera"), std::string::npos) << events;
  EXPECT_TRUE(run.finished.status() == v1::TASK_STATUS_SUCCEEDED ||
              (run.finished.status() == v1::TASK_STATUS_FAILED && !run.finished.status_message().empty()))
      << run.finished.ShortDebugString();

  int captures = 0, described = 0, generated = 0, planned = 0, executed_both = 0;
  for (const v1::TaskEvent& event : run.events) {
    captures += event.has_observation_captured();
    described += event.has_scene_described();
    generated += event.has_subtasks_generated();
    planned += event.has_round_planned();
    if (event.has_round_executed()) {
      int completed = 0;
      for (const v1::ArmRoundOutcome& outcome : event.round_executed().arms()) {
        completed += outcome.outcome() == arm::ARM_OUTCOME_COMPLETED;
      }
      executed_both += completed == 2;
    }
  }
  EXPECT_GE(captures, 2) << "observe, then re-observe after a round" << EventSummary(run);
  EXPECT_GE(described, 1);
  EXPECT_GE(generated, 1);
  EXPECT_GE(planned, 1);
  EXPECT_GE(executed_both, 1) << "a round with both arms completed on the fake controllers" << EventSummary(run)
                              << stack.LogTails();
  EXPECT_GT(CountSetAngles(lab_->controller(0)), 0);
  EXPECT_GT(CountSetAngles(lab_->controller(1)), 0);
  std::printf(
      "dry run: %s; %d captures, %d rounds planned, %d with both arms completed; set_angles left %d, "
      "right %d\n",
      run.finished.ShortDebugString().c_str(), captures, planned, executed_both,
      CountSetAngles(lab_->controller(0)), CountSetAngles(lab_->controller(1)));
}

TEST_F(HardwareDryRunTest, AControllerThatFreezesMidRoundIsAFaultedArmNotAnRpcError) {
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = StartStack();
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;
  // Freeze the right controller as soon as it has a move to do.
  std::thread saboteur([&] {
    if (lab_->controller(1).WaitForCommand("set_angles", 1, absl::Seconds(80))) {
      lab_->controller(1).SetResponsiveness(fake::Responsiveness::kFrozen);
    }
  });
  const TaskRun run = ExecuteTask(stack.orchestrator(), Request(), kSimTaskClientTimeout);
  saboteur.join();
  EXPECT_TRUE(run.stream_status.ok()) << run.stream_status.error_message() << stack.LogTails();
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack.LogTails();
  bool faulted = false, dropped = false;
  for (const v1::TaskEvent& event : run.events) {
    if (event.has_arm_dropped() && event.arm_dropped().arm() == "right") dropped = true;
    if (!event.has_round_executed()) continue;
    for (const v1::ArmRoundOutcome& outcome : event.round_executed().arms()) {
      if (outcome.arm() == "right" && outcome.outcome() == arm::ARM_OUTCOME_FAULTED) {
        faulted = true;
        EXPECT_NE(outcome.reason().find("not responding"), std::string::npos) << outcome.reason();
      }
    }
  }
  EXPECT_TRUE(faulted) << Everything(run) << stack.LogTails();
  std::printf("frozen controller: %s\n", run.finished.ShortDebugString().c_str());
  EXPECT_TRUE(dropped) << Everything(run);
  EXPECT_TRUE(run.finished.status() == v1::TASK_STATUS_SUCCEEDED ||
              (run.finished.status() == v1::TASK_STATUS_FAILED && !run.finished.status_message().empty()))
      << run.finished.ShortDebugString();
}

// Issue 15 point 6: a camera that stops delivering frames stops the loop. The replay session has one frame and
// does not loop, so the re-capture after the first round is UNAVAILABLE naming the session folder.
TEST_F(HardwareDryRunTest, ACameraThatStopsDeliveringFramesStopsTheLoop) {
  StartLabCell(/*loop=*/false);
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = StartStack();
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;
  const TaskRun run = ExecuteTask(stack.orchestrator(), Request(), kSimTaskClientTimeout);
  // A dependency that stays unavailable ends the stream with UNAVAILABLE after the TaskFinished event (the
  // orchestrator's contract, as in integration.dependency_down); the status names the camera's reason.
  EXPECT_TRUE(run.stream_status.ok() ||
              (run.stream_status.error_code() == grpc::StatusCode::UNAVAILABLE &&
               run.stream_status.error_message().find("replay session") != std::string::npos))
      << run.stream_status.error_message() << stack.LogTails();
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack.LogTails();
  EXPECT_EQ(run.finished.status(), v1::TASK_STATUS_FAILED) << run.finished.ShortDebugString();
  EXPECT_NE(run.finished.status_message().find("replay session"), std::string::npos)
      << run.finished.ShortDebugString();
  int captures = 0;
  for (const v1::TaskEvent& event : run.events) captures += event.has_observation_captured();
  EXPECT_EQ(captures, 1) << "one frame, then the loop stops" << EventSummary(run);
  std::printf("camera stopped: %s\n", run.finished.ShortDebugString().c_str());
}

}  // namespace
}  // namespace exs2d::integration
