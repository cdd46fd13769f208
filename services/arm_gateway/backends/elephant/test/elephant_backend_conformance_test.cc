// The shared ArmBackend conformance suite against the elephant backend talking to two fake Pro 630
// controllers over TCP (the real wire protocol), in both motion-completion modes, with the replay camera.
#include <filesystem>
#include <memory>
#include <vector>

#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "services/arm_gateway/backends/elephant/elephant_backend.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"
#include "services/arm_gateway/camera/replay_camera.h"
#include "services/arm_gateway/camera/session_folder.h"
#include "services/arm_gateway/test/arm_backend_conformance.h"

namespace exs2d::arm_gateway::testing {
namespace {

using elephant::testing::FakePro630Controller;

// A one-frame session for the replay camera (the hardware cell's camera in these tests).
absl::StatusOr<std::shared_ptr<camera::Camera>> ReplayCamera() {
  static int counter = 0;
  const std::string folder = (std::filesystem::path(::testing::TempDir()) /
                              absl::StrCat("exs2d_elephant_conformance_", getpid(), "_", ++counter))
                                 .string();
  std::filesystem::remove_all(folder);
  CameraModel model;
  model.intrinsics = {64, 48, 45.0, 45.0, 32.0, 24.0, 0.01, 10.0};
  auto writer = camera::SessionWriter::Create(folder);
  if (!writer.ok()) return writer.status();
  CapturedFrame frame;
  SetCamera(model, &frame);
  frame.color_rgb8 = cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
  frame.depth_m = cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.9f));
  if (absl::Status appended = (*writer)->Append(frame); !appended.ok()) return appended;
  auto replay = camera::ReplayCamera::Create(folder, /*loop=*/true, model);
  if (!replay.ok()) return replay.status();
  return std::shared_ptr<camera::Camera>(std::move(*replay));
}

// Owns the fake controllers for as long as the backend lives.
class ElephantWithFakeControllers final : public ArmBackend {
 public:
  static absl::StatusOr<std::unique_ptr<ArmBackend>> Create(elephant::MotionCompletion completion) {
    auto self = std::unique_ptr<ElephantWithFakeControllers>(new ElephantWithFakeControllers());
    elephant::testing::FakePro630Options controller_options;
    controller_options.time_scale = 10.0;
    elephant::ElephantBackendOptions options;
    options.completion = completion;
    options.separate_stop_connection = completion == elephant::MotionCompletion::kWaitCommandDone;
    options.poll_interval = absl::Milliseconds(2);
    for (const char* name : {"left", "right"}) {
      auto controller = FakePro630Controller::Create(controller_options);
      if (!controller.ok()) return controller.status();
      elephant::ElephantArmOptions arm;
      arm.name = name;
      arm.controller.host = "127.0.0.1";
      arm.controller.port = (*controller)->port();
      options.arms.push_back(arm);
      self->controllers_.push_back(std::move(*controller));
    }
    auto replay = ReplayCamera();
    if (!replay.ok()) return replay.status();
    options.camera = *replay;
    auto backend = elephant::ElephantBackend::Create(options);
    if (!backend.ok()) return backend.status();
    self->backend_ = std::move(*backend);
    return std::unique_ptr<ArmBackend>(std::move(self));
  }

  absl::string_view backend_name() const override { return backend_->backend_name(); }
  absl::StatusOr<std::vector<ArmStatus>> GetArmStates() override { return backend_->GetArmStates(); }
  absl::StatusOr<CapturedFrame> Capture() override { return backend_->Capture(); }
  absl::StatusOr<RoundResult> ExecuteRound(const RoundCommand& command, const std::atomic<bool>& cancel,
                                           const ProgressCallback& progress) override {
    return backend_->ExecuteRound(command, cancel, progress);
  }
  absl::Status EmergencyStop(absl::string_view reason) override { return backend_->EmergencyStop(reason); }
  absl::Status ResetFault(absl::string_view arm) override { return backend_->ResetFault(arm); }

 private:
  ElephantWithFakeControllers() = default;

  // Declared first so it is destroyed last, after the backend's connections.
  std::vector<std::unique_ptr<FakePro630Controller>> controllers_;
  std::unique_ptr<elephant::ElephantBackend> backend_;
};

ArmBackendConformanceParams Params(const std::string& name, elephant::MotionCompletion completion) {
  ArmBackendConformanceParams params;
  params.name = name;
  params.expected_backend_name = "elephant";
  params.expected_arms = {{"left", 6}, {"right", 6}};
  params.make_backend = [completion] { return ElephantWithFakeControllers::Create(completion); };
  params.position_tolerance_rad = 0.01;
  params.takes_time = true;
  params.supports_capture = true;  // Through the replay camera.
  return params;
}

INSTANTIATE_TEST_SUITE_P(
    Elephant, ArmBackendConformanceTest,
    ::testing::Values(Params("poll_check_running", elephant::MotionCompletion::kPollCheckRunning),
                      Params("wait_command_done", elephant::MotionCompletion::kWaitCommandDone)),
    ConformanceParamName);

}  // namespace
}  // namespace exs2d::arm_gateway::testing
