// exs2d_demo: runs one simulated task per family in dual and in sequential mode through the public API, then
// prints a table (reward, rounds, lower bound, Cost, seconds) and writes, per task, a frame strip of the
// top-down observations and a two-arm timeline (which arm did which subtask in which round).
//
//   exs2d_demo --address=127.0.0.1:50050 --out=out/demo [--seed=7] [--families=a,b] [--modes=dual,sequential]
//
// Output: <out>/<family>-<mode>-frames.png, <out>/<family>-<mode>-timeline.png, <out>/summary.md,
// <out>/summary.json. Exit code 0 when every task finished (whatever its reward), 1 otherwise.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(std::string, address, "127.0.0.1:50050", "Orchestrator address.");
ABSL_FLAG(std::string, out, "out/demo", "Output folder.");
ABSL_FLAG(uint64_t, seed, 7, "Episode seed (the same for every family and mode).");
ABSL_FLAG(std::string, families,
          "stack-blocks-in-zone,blocks-in-bowls,symmetric-letters,assemble-kit,roll-in-bowl-then-lid,"
          "carry-tray-to-stand,fold-cloth",
          "Comma-separated task families.");
ABSL_FLAG(std::string, modes, "dual,sequential", "Comma-separated modes: dual, sequential.");
ABSL_FLAG(double, deadline_s, 600, "Deadline per task, seconds.");

namespace {

namespace v1 = exs2d::orchestrator::v1;

struct TaskRecord {
  std::string family;
  std::string mode;
  std::string task_id;
  v1::TaskFinished finished;
  bool finished_seen = false;
  std::string error;
  std::vector<cv::Mat> frames;       // Decoded thumbnails, in order.
  std::vector<uint32_t> frame_round;  // Round each frame follows.
  std::map<uint32_t, std::vector<exs2d::coordination::v1::Assignment>> rounds;
  std::map<std::string, bool> done;  // subtask -> verified done
  std::map<std::string, std::string> subtask_text;
};

cv::Scalar ArmColor(const std::string& arm) {
  return arm == "left" ? cv::Scalar(167, 121, 78) : cv::Scalar(89, 87, 255);  // BGR: Tableau blue / red.
}

void WriteFrameStrip(const TaskRecord& r, const std::string& path) {
  if (r.frames.empty()) return;
  std::vector<cv::Mat> tiles;
  for (size_t i = 0; i < r.frames.size(); ++i) {
    cv::Mat tile;
    cv::cvtColor(r.frames[i], tile, cv::COLOR_RGB2BGR);
    cv::resize(tile, tile, cv::Size(240, tile.rows * 240 / tile.cols));
    cv::rectangle(tile, {0, 0}, {tile.cols, 22}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(tile, r.frame_round[i] == 0 ? "start" : absl::StrCat("after round ", r.frame_round[i]), {6, 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  cv::Mat strip;
  cv::hconcat(tiles, strip);
  cv::imwrite(path, strip);
}

void WriteTimeline(const TaskRecord& r, const std::string& path) {
  const int rounds = r.rounds.empty() ? 1 : static_cast<int>(r.rounds.rbegin()->first);
  const int cell_w = 150, cell_h = 54, left = 70, top = 44;
  cv::Mat image(top + 2 * cell_h + 30, left + rounds * cell_w + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, absl::StrCat(r.family, " (", r.mode, "): ", rounds, " rounds"), {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const std::vector<std::string> arms = {"left", "right"};
  for (int a = 0; a < 2; ++a) {
    cv::putText(image, arms[a], {8, top + a * cell_h + 32}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ArmColor(arms[a]), 2,
                cv::LINE_AA);
  }
  for (int k = 1; k <= rounds; ++k) {
    cv::putText(image, absl::StrCat("r", k), {left + (k - 1) * cell_w + cell_w / 2 - 10, top + 2 * cell_h + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  for (const auto& [round, assignments] : r.rounds) {
    for (const auto& a : assignments) {
      const int row = a.arm() == "left" ? 0 : 1;
      const cv::Point p0(left + (static_cast<int>(round) - 1) * cell_w + 3, top + row * cell_h + 3);
      const cv::Point p1(p0.x + cell_w - 6, p0.y + cell_h - 6);
      cv::rectangle(image, p0, p1, ArmColor(a.arm()), cv::FILLED);
      std::string label = a.subtask_id();
      if (a.pipelined()) label += " (pipe)";
      cv::putText(image, label, {p0.x + 6, p0.y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
      auto text = r.subtask_text.find(a.subtask_id());
      if (text != r.subtask_text.end()) {
        std::string short_text = text->second.substr(0, 22);
        cv::putText(image, short_text, {p0.x + 6, p0.y + 40}, cv::FONT_HERSHEY_SIMPLEX, 0.33,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      }
    }
  }
  cv::imwrite(path, image);
}

TaskRecord RunTask(v1::OrchestratorService::Stub* stub, const std::string& family, const std::string& mode) {
  TaskRecord record;
  record.family = family;
  record.mode = mode;
  v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family(family);
  request.mutable_sim_episode()->set_seed(absl::GetFlag(FLAGS_seed));
  request.mutable_sim_episode()->set_split(exs2d::arm::v1::TASK_SPLIT_EVAL);
  request.mutable_options()->set_mode(mode == "sequential" ? v1::EXECUTION_MODE_SEQUENTIAL : v1::EXECUTION_MODE_DUAL);
  request.mutable_options()->set_deadline_s(absl::GetFlag(FLAGS_deadline_s));
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(absl::GetFlag(FLAGS_deadline_s) + 30)));
  auto reader = stub->ExecuteTask(&context, request);
  v1::ExecuteTaskResponse response;
  while (reader->Read(&response)) {
    const v1::TaskEvent& event = response.event();
    record.task_id = event.task_id();
    switch (event.event_case()) {
      case v1::TaskEvent::kObservationCaptured: {
        const auto& thumbnail = event.observation_captured().thumbnail();
        if (!thumbnail.data().empty()) {
          std::vector<uint8_t> bytes(thumbnail.data().begin(), thumbnail.data().end());
          cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
          if (!bgr.empty()) {
            cv::Mat rgb;
            cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
            record.frames.push_back(rgb);
            record.frame_round.push_back(event.observation_captured().round());
          }
        }
        break;
      }
      case v1::TaskEvent::kSubtasksGenerated:
        for (const auto& s : event.subtasks_generated().dag().subtasks()) record.subtask_text[s.id()] = s.text();
        break;
      case v1::TaskEvent::kRoundPlanned:
        record.rounds[event.round_planned().round()].assign(event.round_planned().assignments().begin(),
                                                            event.round_planned().assignments().end());
        break;
      case v1::TaskEvent::kFinished:
        record.finished = event.finished();
        record.finished_seen = true;
        break;
      default:
        break;
    }
  }
  grpc::Status status = reader->Finish();
  if (!status.ok()) record.error = status.error_message();
  return record;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::string out = absl::GetFlag(FLAGS_out);
  std::string partial = out.front() == '/' ? "/" : "";
  for (const std::string& part : std::vector<std::string>(absl::StrSplit(out, '/'))) {
    if (part.empty()) continue;
    partial = partial.empty() || partial == "/" ? absl::StrCat(partial, part) : absl::StrCat(partial, "/", part);
    if (!partial.empty()) mkdir(partial.c_str(), 0755);
  }
  auto channel = grpc::CreateChannel(absl::GetFlag(FLAGS_address), grpc::InsecureChannelCredentials());
  auto stub = v1::OrchestratorService::NewStub(channel);

  std::vector<TaskRecord> records;
  for (const std::string& family : std::vector<std::string>(absl::StrSplit(absl::GetFlag(FLAGS_families), ','))) {
    for (const std::string& mode : std::vector<std::string>(absl::StrSplit(absl::GetFlag(FLAGS_modes), ','))) {
      std::printf("running %s (%s)...\n", family.c_str(), mode.c_str());
      std::fflush(stdout);
      TaskRecord record = RunTask(stub.get(), family, mode);
      const std::string stem = absl::StrCat(out, "/", family, "-", mode);
      WriteFrameStrip(record, stem + "-frames.png");
      WriteTimeline(record, stem + "-timeline.png");
      records.push_back(std::move(record));
    }
  }

  nlohmann::json json = nlohmann::json::array();
  std::string table = "| family | mode | status | reward | rounds | lower bound | Cost (m) | seconds |\n"
                      "|---|---|---|---:|---:|---:|---:|---:|\n";
  bool all_finished = true;
  std::printf("\n%-22s %-11s %-10s %7s %7s %12s %9s %8s\n", "family", "mode", "status", "reward", "rounds",
              "lower bound", "Cost (m)", "seconds");
  for (const TaskRecord& r : records) {
    const v1::TaskMetrics& m = r.finished.metrics();
    std::string status = r.finished_seen ? v1::TaskStatus_Name(r.finished.status()).substr(12) : "ERROR";
    if (!r.finished_seen) all_finished = false;
    std::printf("%-22s %-11s %-10s %7.3f %7u %12u %9.3f %8.1f%s\n", r.family.c_str(), r.mode.c_str(), status.c_str(),
                m.reward(), m.rounds(), m.rounds_lower_bound(), m.cost_m(), m.wall_time_s(),
                r.error.empty() ? "" : absl::StrCat("  ", r.error).c_str());
    // A task that did not succeed says why (sequential mode on a two-arm family: "needs two arms at once").
    if (r.finished_seen && r.finished.status() != v1::TASK_STATUS_SUCCEEDED) {
      std::printf("    %s\n", r.finished.status_message().c_str());
    }
    table += absl::StrFormat("| %s | %s | %s | %.3f | %u | %u | %.3f | %.1f |\n", r.family, r.mode, status,
                             m.reward(), m.rounds(), m.rounds_lower_bound(), m.cost_m(), m.wall_time_s());
    json.push_back({{"family", r.family}, {"mode", r.mode}, {"task_id", r.task_id}, {"status", status},
                    {"reward", m.reward()}, {"rounds", m.rounds()}, {"rounds_lower_bound", m.rounds_lower_bound()},
                    {"cost_m", m.cost_m()}, {"wall_time_s", m.wall_time_s()}, {"error", r.error},
                    {"status_message", r.finished.status_message()}});
  }
  std::ofstream(out + "/summary.md") << table;
  std::ofstream(out + "/summary.json") << json.dump(2) << "\n";
  std::printf("\nwrote %s/summary.md, summary.json and per task *-frames.png, *-timeline.png\n", out.c_str());
  return all_finished ? 0 : 1;
}
