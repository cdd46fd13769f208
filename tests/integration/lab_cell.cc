#include "tests/integration/lab_cell.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "common/cell/cell_config.h"
#include "tests/support/service_process.h"

namespace exs2d::integration {
namespace {

namespace fake = ::exs2d::arm_gateway::elephant::testing;

constexpr char kLabCell[] = "deploy/cells/pro630_lab.yaml";
// The ports the lab cell file gives its two controllers, rewritten to the fakes' (left, right).
constexpr const char* kControllerPorts[2] = {"port: 5001", "port: 5002"};

}  // namespace

absl::StatusOr<std::unique_ptr<FakeLabCell>> FakeLabCell::Start(const FakeLabCellOptions& options) {
  if (options.folder.empty() || options.session.empty()) {
    return absl::InvalidArgumentError("FakeLabCellOptions: folder and session are required");
  }
  const std::string source = testing::SourcePath(kLabCell);
  absl::StatusOr<cell::CellConfig> config = cell::LoadCellConfigFile(source);
  if (!config.ok()) return config.status();
  if (config->arms.size() != 2) {
    return absl::InvalidArgumentError(
        absl::StrCat(kLabCell, ": expected two arms, has ", config->arms.size()));
  }
  std::ifstream file(source);
  std::stringstream read;
  read << file.rdbuf();
  std::string text = read.str();
  for (const char* port : kControllerPorts) {
    if (text.find(port) == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat(kLabCell, " has no '", port, "' to rewrite"));
    }
  }
  const size_t driver = text.find("\n  driver:");
  if (driver == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(kLabCell, " has no camera.driver block to replace"));
  }

  auto cell = std::unique_ptr<FakeLabCell>(new FakeLabCell());
  // Each controller starts where the cell file parks its arm, as a real cell's arms wait between tasks.
  for (size_t i = 0; i < config->arms.size(); ++i) {
    const cell::ArmConfig& arm = config->arms[i];
    if (absl::StrCat("port: ", arm.hardware.port) != kControllerPorts[i]) {
      return absl::InvalidArgumentError(
          absl::StrCat(kLabCell, ": arm '", arm.name, "' is not on ", kControllerPorts[i]));
    }
    if (arm.park_joints_rad.size() != 6) {
      return absl::InvalidArgumentError(
          absl::StrCat(kLabCell, ": arm '", arm.name, "' has no 6-joint park pose"));
    }
    fake::FakePro630Options controller;
    for (size_t j = 0; j < 6; ++j) controller.initial_angles_deg[j] = arm.park_joints_rad[j] * 180.0 / M_PI;
    controller.time_scale = options.controller_time_scale;
    absl::StatusOr<std::unique_ptr<Controller>> started = fake::FakePro630Controller::Create(controller);
    if (!started.ok()) return started.status();
    cell->controllers_.push_back(std::move(*started));
  }

  text = text.substr(0, driver + 1);
  text =
      absl::StrReplaceAll(text, {{kControllerPorts[0], absl::StrCat("port: ", cell->controllers_[0]->port())},
                                 {kControllerPorts[1], absl::StrCat("port: ", cell->controllers_[1]->port())},
                                 {"../robots/", testing::SourcePath("deploy/robots/")}});
  absl::StrAppend(&text, "  driver:\n    type: replay\n    folder: ", options.session.string(),
                  "\n    loop: ", options.loop_replay ? "true" : "false", "\n");
  cell->cell_path_ = (options.folder / "lab_cell.yaml").string();
  std::ofstream out(cell->cell_path_);
  out << text;
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write ", cell->cell_path_));
  return cell;
}

}  // namespace exs2d::integration
