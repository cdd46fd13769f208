// exs2dctl: command-line client of the ExS2D public API.
//
//   exs2dctl execute "put the blocks in the bowls with matching colors" [--family=blocks-in-bowls --seed=3]
//            [--mode=dual|sequential] [--allocation=optimal|paper_greedy|fixed|no_precedence|sequential]
//            [--mask=adaptive|fixed|none] [--max_rounds=N] [--request_id=ID]
//   exs2dctl watch TASK_ID [--after=SEQ]
//   exs2dctl get TASK_ID
//   exs2dctl list [--status=succeeded|failed|running|...] [--page_size=N] [--page_token=T]
//   exs2dctl cancel TASK_ID [--reason=TEXT]
//   exs2dctl recording TASK_ID [--out=FILE]   the task's MCAP recording (default TASK_ID.mcap; open it in
//                                             Foxglove Studio)
//
// Connection: --address (or EXS2D_ADDRESS, default 127.0.0.1:50050), --token (or EXS2D_TOKEN), --tls_ca (or
// EXS2D_TLS_CA) for TLS, --tls_cert/--tls_key for mutual TLS. --json prints every event / result as JSON.
// Exit code: 0 when the command (and an executed task) succeeded, 1 otherwise, 2 for bad usage.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/client/channel_factory.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"

ABSL_FLAG(std::string, address, "", "Orchestrator address (default $EXS2D_ADDRESS or 127.0.0.1:50050).");
ABSL_FLAG(std::string, token, "", "Bearer token (default $EXS2D_TOKEN).");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA to verify the server; turns TLS on (default $EXS2D_TLS_CA).");
ABSL_FLAG(std::string, tls_cert, "", "PEM client certificate for mutual TLS.");
ABSL_FLAG(std::string, tls_key, "", "PEM client key for mutual TLS.");
ABSL_FLAG(bool, json, false, "Print JSON instead of text.");
ABSL_FLAG(std::string, family, "", "execute: simulated task family to reset a new world to.");
ABSL_FLAG(uint64_t, seed, 0, "execute: episode seed.");
ABSL_FLAG(std::string, split, "eval", "execute: train | eval.");
ABSL_FLAG(std::string, mode, "dual", "execute: dual | sequential.");
ABSL_FLAG(std::string, allocation, "optimal", "execute: optimal | paper_greedy | fixed | no_precedence | sequential.");
ABSL_FLAG(std::string, mask, "adaptive", "execute: adaptive | fixed | none.");
ABSL_FLAG(uint32_t, max_rounds, 0, "execute: round limit (0 = the episode's or the server's).");
ABSL_FLAG(double, deadline_s, 0, "execute: task deadline in seconds (0 = server default).");
ABSL_FLAG(std::string, request_id, "", "execute: client request id (idempotency key).");
ABSL_FLAG(std::string, cell, "", "execute: cell id.");
ABSL_FLAG(uint64_t, after, 0, "watch: replay events after this sequence number.");
ABSL_FLAG(std::string, status, "", "list: only tasks with this status.");
ABSL_FLAG(uint32_t, page_size, 20, "list: tasks per page.");
ABSL_FLAG(std::string, page_token, "", "list: token of the next page.");
ABSL_FLAG(std::string, reason, "", "cancel: why.");
ABSL_FLAG(std::string, out, "", "recording: output file (default <task id>.mcap).");

namespace {

namespace v1 = exs2d::orchestrator::v1;

std::string Env(const char* name, const std::string& fallback = "") {
  const char* value = std::getenv(name);
  return value != nullptr ? value : fallback;
}

std::string Json(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(message, &out, options).ok()) out = "{}";
  return out;
}

std::string StatusName(v1::TaskStatus status) {
  std::string name = v1::TaskStatus_Name(status);
  return absl::AsciiStrToLower(name.substr(std::string("TASK_STATUS_").size()));
}

std::string Bar(uint32_t done, uint32_t total, int width = 20) {
  const int filled = total == 0 ? 0 : static_cast<int>(width * std::min(done, total) / total);
  return absl::StrCat("[", std::string(filled, '#'), std::string(width - filled, '.'), "]");
}

// Prints one event as a line of live progress.
void PrintEvent(const v1::TaskEvent& event, uint32_t* done, uint32_t* total) {
  switch (event.event_case()) {
    case v1::TaskEvent::kAccepted:
      std::printf("task %s accepted: \"%s\"%s\n", event.task_id().c_str(), event.accepted().instruction().c_str(),
                  event.accepted().world_id().empty() ? "" : absl::StrCat(" (world ", event.accepted().world_id(), ")").c_str());
      break;
    case v1::TaskEvent::kSceneDescribed:
      std::printf("  scene: %u objects\n", event.scene_described().object_count());
      break;
    case v1::TaskEvent::kSubtasksGenerated: {
      const auto& g = event.subtasks_generated();
      *total = static_cast<uint32_t>(g.dag().subtasks_size());
      std::printf("  %s%d subtasks (%s), at least %u rounds\n", g.replanned() ? "re-planned: " : "",
                  g.dag().subtasks_size(), g.backend().c_str(), g.rounds_lower_bound());
      for (const auto& s : g.dag().subtasks()) {
        std::printf("    %-4s %s%s\n", s.id().c_str(), s.text().c_str(),
                    s.predecessors().empty() ? "" : absl::StrCat("  (after ", absl::StrJoin(s.predecessors(), ", "), ")").c_str());
      }
      break;
    }
    case v1::TaskEvent::kRoundPlanned: {
      std::vector<std::string> parts;
      for (const auto& a : event.round_planned().assignments()) {
        parts.push_back(absl::StrCat(a.arm(), "→", a.subtask_id(), a.pipelined() ? " (pipelined)" : ""));
      }
      std::printf("  round %-3u %s  %s%s\n", event.round_planned().round(), Bar(*done, *total).c_str(),
                  absl::StrJoin(parts, ", ").c_str(),
                  event.round_planned().single_arm_fallback() ? "  [one arm: fallback]" : "");
      break;
    }
    case v1::TaskEvent::kSubtaskDone:
      ++*done;
      std::printf("           %s  %s done by %s\n", Bar(*done, *total).c_str(),
                  event.subtask_done().subtask_id().c_str(), event.subtask_done().arm().c_str());
      break;
    case v1::TaskEvent::kSubtaskRetried:
      std::printf("           retry %s (attempt %u): %s\n", event.subtask_retried().subtask_id().c_str(),
                  event.subtask_retried().attempt(), event.subtask_retried().reason().c_str());
      break;
    case v1::TaskEvent::kSubtaskFailed:
      std::printf("           FAILED %s: %s\n", event.subtask_failed().subtask_id().c_str(),
                  event.subtask_failed().reason().c_str());
      break;
    case v1::TaskEvent::kArmDropped:
      std::printf("  arm %s dropped: %s\n", event.arm_dropped().arm().c_str(), event.arm_dropped().reason().c_str());
      break;
    default:
      break;
  }
}

void PrintSummary(const v1::TaskFinished& finished) {
  const v1::TaskMetrics& m = finished.metrics();
  std::printf("\n%-10s %-8s %-7s %-12s %-8s %-9s\n", "status", "reward", "rounds", "lower bound", "Cost m", "seconds");
  std::printf("%-10s %-8s %-7u %-12u %-8.3f %-9.2f\n", StatusName(finished.status()).c_str(),
              m.reward_available() ? absl::StrFormat("%.3f", m.reward()).c_str() : "n/a", m.rounds(),
              m.rounds_lower_bound(), m.cost_m(), m.wall_time_s());
  std::printf("subtasks: %u/%u done, %u failed, %u retries; %s\n", m.subtasks_done(), m.subtasks_total(),
              m.subtasks_failed(), m.retries(), finished.status_message().c_str());
  if (m.stage_times_size() > 0) {
    std::vector<std::string> stages;
    for (const auto& t : m.stage_times()) stages.push_back(absl::StrFormat("%s %.2fs", t.stage(), t.seconds()));
    std::printf("time per stage: %s\n", absl::StrJoin(stages, ", ").c_str());
  }
}

template <typename Response>
int Stream(grpc::ClientReader<Response>* reader, bool json) {
  Response response;
  uint32_t done = 0;
  uint32_t total = 0;
  bool succeeded = false;
  while (reader->Read(&response)) {
    const v1::TaskEvent& event = response.event();
    if (json) {
      std::cout << Json(event) << std::endl;
    } else {
      PrintEvent(event, &done, &total);
    }
    if (event.has_finished()) {
      succeeded = event.finished().status() == v1::TASK_STATUS_SUCCEEDED;
      if (!json) PrintSummary(event.finished());
    }
  }
  grpc::Status status = reader->Finish();
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s (code %d)\n", status.error_message().c_str(), status.error_code());
    return 1;
  }
  return succeeded ? 0 : 1;
}

template <typename Enum>
bool ParseEnum(const std::string& value, const std::string& prefix, bool (*parse)(const std::string&, Enum*), Enum* out) {
  return parse(prefix + absl::AsciiStrToUpper(value), out);
}

int Usage() {
  std::fprintf(stderr, "usage: exs2dctl execute|watch|get|list|cancel|recording ... (see --help)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("exs2dctl execute|watch|get|list|cancel|recording: the ExS2D command-line client");
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  if (args.size() < 2) return Usage();
  const std::string command = args[1];
  const bool json = absl::GetFlag(FLAGS_json);

  exs2d::ChannelOptions options;
  options.target = absl::GetFlag(FLAGS_address).empty() ? Env("EXS2D_ADDRESS", "127.0.0.1:50050") : absl::GetFlag(FLAGS_address);
  options.bearer_token = absl::GetFlag(FLAGS_token).empty() ? Env("EXS2D_TOKEN") : absl::GetFlag(FLAGS_token);
  options.tls.ca_file = absl::GetFlag(FLAGS_tls_ca).empty() ? Env("EXS2D_TLS_CA") : absl::GetFlag(FLAGS_tls_ca);
  options.tls.enabled = !options.tls.ca_file.empty();
  options.tls.cert_file = absl::GetFlag(FLAGS_tls_cert);
  options.tls.key_file = absl::GetFlag(FLAGS_tls_key);
  options.load_balancing = exs2d::ChannelOptions::LoadBalancing::kPickFirst;
  options.idempotent_methods = {"exs2d.orchestrator.v1.OrchestratorService/GetTask",
                                "exs2d.orchestrator.v1.OrchestratorService/ListTasks"};
  auto channel = exs2d::ChannelFactory::Create(options);
  if (!channel.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(channel.status().message()).c_str());
    return 2;
  }
  auto stub = v1::OrchestratorService::NewStub(*channel);

  if (command == "execute") {
    v1::ExecuteTaskRequest request;
    if (args.size() >= 3) request.set_instruction(args[2]);
    request.set_cell_id(absl::GetFlag(FLAGS_cell));
    request.set_client_request_id(absl::GetFlag(FLAGS_request_id));
    if (!absl::GetFlag(FLAGS_family).empty()) {
      request.mutable_sim_episode()->set_family(absl::GetFlag(FLAGS_family));
      request.mutable_sim_episode()->set_seed(absl::GetFlag(FLAGS_seed));
      request.mutable_sim_episode()->set_split(absl::GetFlag(FLAGS_split) == "train" ? exs2d::arm::v1::TASK_SPLIT_TRAIN
                                                                                     : exs2d::arm::v1::TASK_SPLIT_EVAL);
    }
    v1::TaskOptions* o = request.mutable_options();
    v1::ExecutionMode mode;
    exs2d::coordination::v1::AllocationMode allocation;
    exs2d::grounding::v1::MaskMode mask;
    if (!ParseEnum(absl::GetFlag(FLAGS_mode), "EXECUTION_MODE_", &v1::ExecutionMode_Parse, &mode) ||
        !ParseEnum(absl::GetFlag(FLAGS_allocation), "ALLOCATION_MODE_", &exs2d::coordination::v1::AllocationMode_Parse,
                   &allocation) ||
        !ParseEnum(absl::GetFlag(FLAGS_mask), "MASK_MODE_", &exs2d::grounding::v1::MaskMode_Parse, &mask)) {
      std::fprintf(stderr, "error: unknown --mode, --allocation or --mask value\n");
      return 2;
    }
    o->set_mode(mode);
    o->set_allocation_mode(allocation);
    o->set_mask_mode(mask);
    o->set_max_rounds(absl::GetFlag(FLAGS_max_rounds));
    o->set_deadline_s(absl::GetFlag(FLAGS_deadline_s));
    grpc::ClientContext context;
    auto reader = stub->ExecuteTask(&context, request);
    return Stream(reader.get(), json);
  }
  if (command == "watch") {
    if (args.size() < 3) return Usage();
    v1::WatchTaskRequest request;
    request.set_task_id(args[2]);
    request.set_after_sequence(absl::GetFlag(FLAGS_after));
    grpc::ClientContext context;
    auto reader = stub->WatchTask(&context, request);
    return Stream(reader.get(), json);
  }
  if (command == "get" || command == "cancel") {
    if (args.size() < 3) return Usage();
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(40));
    v1::Task task;
    grpc::Status status;
    if (command == "get") {
      v1::GetTaskRequest request;
      request.set_task_id(args[2]);
      v1::GetTaskResponse response;
      status = stub->GetTask(&context, request, &response);
      task = response.task();
    } else {
      v1::CancelTaskRequest request;
      request.set_task_id(args[2]);
      request.set_reason(absl::GetFlag(FLAGS_reason));
      v1::CancelTaskResponse response;
      status = stub->CancelTask(&context, request, &response);
      task = response.task();
    }
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s (code %d)\n", status.error_message().c_str(), status.error_code());
      return 1;
    }
    if (json) {
      std::cout << Json(task) << std::endl;
    } else {
      std::printf("%s  %s  \"%s\"\n", task.task_id().c_str(), StatusName(task.status()).c_str(), task.instruction().c_str());
      v1::TaskFinished summary;
      summary.set_status(task.status());
      summary.set_status_message(task.status_message());
      *summary.mutable_metrics() = task.metrics();
      PrintSummary(summary);
    }
    return 0;
  }
  if (command == "recording") {
    if (args.size() < 3) return Usage();
    const std::string path = absl::GetFlag(FLAGS_out).empty() ? absl::StrCat(args[2], ".mcap") : absl::GetFlag(FLAGS_out);
    v1::GetTaskRecordingRequest request;
    request.set_task_id(args[2]);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(300));
    auto reader = stub->GetTaskRecording(&context, request);
    std::ofstream out;
    v1::GetTaskRecordingResponse chunk;
    uint64_t written = 0;
    uint64_t total = 0;
    while (reader->Read(&chunk)) {
      if (!out.is_open()) out.open(path, std::ios::binary | std::ios::trunc);
      out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
      written += chunk.data().size();
      total = chunk.total_bytes();
    }
    const grpc::Status status = reader->Finish();
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s (code %d)\n", status.error_message().c_str(), status.error_code());
      return 1;
    }
    out.close();
    if (!out || written != total) {
      std::fprintf(stderr, "error: wrote %llu of %llu bytes to %s\n", static_cast<unsigned long long>(written),
                   static_cast<unsigned long long>(total), path.c_str());
      return 1;
    }
    std::printf("%s: %llu bytes (MCAP; open in Foxglove Studio)\n", path.c_str(),
                static_cast<unsigned long long>(written));
    return 0;
  }
  if (command == "list") {
    v1::ListTasksRequest request;
    request.set_page_size(absl::GetFlag(FLAGS_page_size));
    request.set_page_token(absl::GetFlag(FLAGS_page_token));
    if (!absl::GetFlag(FLAGS_status).empty()) {
      v1::TaskStatus status;
      if (!ParseEnum(absl::GetFlag(FLAGS_status), "TASK_STATUS_", &v1::TaskStatus_Parse, &status)) {
        std::fprintf(stderr, "error: unknown --status\n");
        return 2;
      }
      request.set_status_filter(status);
    }
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::ListTasksResponse response;
    grpc::Status status = stub->ListTasks(&context, request, &response);
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s (code %d)\n", status.error_message().c_str(), status.error_code());
      return 1;
    }
    if (json) {
      std::cout << Json(response) << std::endl;
      return 0;
    }
    std::printf("%-28s %-12s %-7s %-8s %s\n", "task", "status", "rounds", "reward", "instruction");
    for (const v1::Task& task : response.tasks()) {
      std::printf("%-28s %-12s %-7u %-8s %s\n", task.task_id().c_str(), StatusName(task.status()).c_str(),
                  task.metrics().rounds(),
                  task.metrics().reward_available() ? absl::StrFormat("%.3f", task.metrics().reward()).c_str() : "-",
                  task.instruction().c_str());
    }
    if (!response.next_page_token().empty()) std::printf("next page: --page_token=%s\n", response.next_page_token().c_str());
    return 0;
  }
  return Usage();
}
