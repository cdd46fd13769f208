// exs2d_kinesthetic_record: records single-arm demonstrations on the lab cell by guiding one Pro 630 arm in
// free-drive (README.md in this folder). Talks to that arm's controller directly (stop the arm gateway first:
// one client at a time on a hardware cell) and reads the camera the cell file names.
//
//   exs2d_kinesthetic_record --cell=deploy/cells/pro630_lab.yaml --arm=left --out=/data/demos/lab-01
//       --family=blocks-in-bowls
//
// At the prompt: `e <id> <instruction...>` begins an episode (free-drive on), `p <object_id> [words...]` records
// the pick (camera frame + tool pose), `l <target_id> [words...]` the place, `x` ends the episode (free-drive
// off), `q` writes the dataset and quits. Exit 0 on success; 1 on an error (the reason printed); 2 on bad flags.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/cell/cell_model.h"
#include "common/cell/workspace_bounds_of.h"
#include "services/arm_gateway/camera/camera_registry.h"
#include "tools/kinesthetic/kinesthetic_recorder.h"

ABSL_FLAG(std::string, cell, "deploy/cells/pro630_lab.yaml", "cell file (controller address, camera driver)");
ABSL_FLAG(std::string, arm, "left", "the arm to guide");
ABSL_FLAG(std::string, out, "", "dataset folder to create (must not exist or be empty)");
ABSL_FLAG(std::string, family, "kinesthetic", "task family name written with each episode");
ABSL_FLAG(std::string, split, "train", "dataset split: train or eval");

namespace {

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "exs2d_kinesthetic_record: %s\n", message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  namespace ex = exs2d;
  if (absl::GetFlag(FLAGS_out).empty()) return Fail(2, "--out: required");
  absl::StatusOr<ex::cell::CellConfig> config = ex::cell::LoadCellConfigFile(absl::GetFlag(FLAGS_cell));
  if (!config.ok()) return Fail(2, std::string(config.status().message()));
  absl::StatusOr<std::unique_ptr<ex::cell::CellModel>> cell = ex::cell::CellModel::Create(*config);
  if (!cell.ok()) return Fail(2, std::string(cell.status().message()));
  const ex::cell::ArmConfig* arm_config = config->FindArm(absl::GetFlag(FLAGS_arm));
  if (arm_config == nullptr) return Fail(2, absl::StrCat("--arm: no arm '", absl::GetFlag(FLAGS_arm), "' in the cell"));
  std::shared_ptr<const ex::robot::RobotModel> robot;
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();
  for (const ex::cell::CellArm& arm : (*cell)->arms()) {
    if (arm.name == arm_config->name) {
      robot = arm.robot;
      base_in_world = arm.base_in_world;
    }
  }
  absl::StatusOr<std::unique_ptr<ex::arm_gateway::camera::Camera>> camera =
      ex::arm_gateway::camera::MakeCamera(config->camera);
  if (!camera.ok()) return Fail(1, std::string(camera.status().message()));
  ex::arm_gateway::elephant::Pro630ClientOptions client_options;
  client_options.host = arm_config->hardware.host;
  client_options.port = arm_config->hardware.port;
  absl::StatusOr<std::unique_ptr<ex::arm_gateway::elephant::Pro630Client>> client =
      ex::arm_gateway::elephant::Pro630Client::Create(client_options);
  if (!client.ok()) return Fail(2, std::string(client.status().message()));

  ex::demos::DatasetInfo info;
  info.source = ex::demos::DemoSource::kKinesthetic;
  info.split = absl::GetFlag(FLAGS_split);
  info.families = {absl::GetFlag(FLAGS_family)};
  std::vector<std::string> args(argv, argv + argc);
  info.created_by = absl::StrJoin(args, " ");
  absl::StatusOr<std::unique_ptr<ex::demos::DemoWriter>> writer =
      ex::demos::DemoWriter::Create(absl::GetFlag(FLAGS_out), info);
  if (!writer.ok()) return Fail(1, std::string(writer.status().message()));

  ex::kinesthetic::KinestheticRecorderOptions options;
  options.cell_id = config->name;
  options.base_in_world = base_in_world;
  options.tool_pose_in_base = [robot](const Eigen::VectorXd& q) { return robot->ToolPose(q); };
  const ex::cell::WorkspaceConfig& w = config->workspace;
  options.workspace = ex::cell::BoundsOf(w);
  absl::StatusOr<std::unique_ptr<ex::kinesthetic::KinestheticRecorder>> recorder =
      ex::kinesthetic::KinestheticRecorder::Create(options, client->get(), camera->get(), writer->get());
  if (!recorder.ok()) return Fail(2, std::string(recorder.status().message()));

  std::printf("e <id> <instruction>: begin episode | p <object> [words]: pick | l <target> [words]: place | "
              "x: end episode | q: quit\n");
  std::string line;
  bool open = false;
  while (std::printf("> "), std::fflush(stdout), std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string command, id;
    in >> command >> id;
    std::string rest;
    std::getline(in, rest);
    if (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
    absl::Status status;
    if (command == "e") {
      status = (*recorder)->BeginEpisode(id, absl::GetFlag(FLAGS_family), rest);
      open = status.ok();
    } else if (command == "p") {
      ex::domain::ObjectRef object;
      object.object_id = id;
      object.description = rest;
      status = (*recorder)->MarkPick(object, rest);
    } else if (command == "l") {
      ex::domain::ObjectRef target;
      target.object_id = id;
      target.description = rest;
      status = (*recorder)->MarkPlace(target);
    } else if (command == "x") {
      status = (*recorder)->EndEpisode();
      open = false;
    } else if (command == "q") {
      break;
    } else if (!command.empty()) {
      status = absl::InvalidArgumentError(absl::StrCat("unknown command '", command, "'"));
    }
    if (!status.ok()) {
      std::printf("error: %s\n", std::string(status.message()).c_str());
    } else if (command == "p" || command == "l") {
      absl::StatusOr<Eigen::Isometry3d> tool = (*recorder)->ToolPose();
      if (tool.ok()) {
        std::printf("recorded %s at (%.3f, %.3f, %.3f) m\n", command == "p" ? "pick" : "place",
                    tool->translation().x(), tool->translation().y(), tool->translation().z());
      }
    }
  }
  if (open) {
    absl::Status ended = (*recorder)->EndEpisode();
    if (!ended.ok()) std::printf("error: %s\n", std::string(ended.message()).c_str());
  }
  absl::Status closed = (*writer)->Close();
  if (!closed.ok()) return Fail(1, std::string(closed.message()));
  std::printf("wrote %d episodes to %s\n", (*writer)->episodes_written(), absl::GetFlag(FLAGS_out).c_str());
  return 0;
}
