#include "tools/bench/episode_client.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"

namespace exs2d::bench {
namespace {

namespace v1 = exs2d::orchestrator::v1;
namespace coordination = exs2d::coordination::v1;
namespace grounding = exs2d::grounding::v1;

coordination::AllocationMode ToProto(AllocationMode mode) {
  switch (mode) {
    case AllocationMode::kPaperGreedy:
      return coordination::ALLOCATION_MODE_PAPER_GREEDY;
    case AllocationMode::kOptimal:
      return coordination::ALLOCATION_MODE_OPTIMAL;
    case AllocationMode::kFixed:
      return coordination::ALLOCATION_MODE_FIXED;
    case AllocationMode::kNoPrecedence:
      return coordination::ALLOCATION_MODE_NO_PRECEDENCE;
    case AllocationMode::kSequential:
      return coordination::ALLOCATION_MODE_SEQUENTIAL;
  }
  return coordination::ALLOCATION_MODE_UNSPECIFIED;
}

grounding::MaskMode ToProto(MaskMode mode) {
  switch (mode) {
    case MaskMode::kAdaptive:
      return grounding::MASK_MODE_ADAPTIVE;
    case MaskMode::kFixed:
      return grounding::MASK_MODE_FIXED;
    case MaskMode::kNone:
      return grounding::MASK_MODE_NONE;
  }
  return grounding::MASK_MODE_UNSPECIFIED;
}

std::string StatusName(v1::TaskStatus status) {
  const std::string name = v1::TaskStatus_Name(status);
  constexpr absl::string_view kPrefix = "TASK_STATUS_";
  return name.rfind(kPrefix.data(), 0) == 0 ? name.substr(kPrefix.size()) : name;
}

}  // namespace

struct EpisodeClient::Impl {
  Options options;
  std::unique_ptr<v1::OrchestratorService::Stub> stub;
};

absl::StatusOr<std::unique_ptr<EpisodeClient>> EpisodeClient::Create(Options options) {
  if (options.address.empty()) return absl::InvalidArgumentError("--address: empty");
  if (!(options.deadline_s > 0.0)) return absl::InvalidArgumentError("--deadline_s: must be positive");
  auto impl = std::make_unique<Impl>();
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  impl->stub = v1::OrchestratorService::NewStub(
      grpc::CreateCustomChannel(options.address, grpc::InsecureChannelCredentials(), args));
  impl->options = std::move(options);
  return std::unique_ptr<EpisodeClient>(new EpisodeClient(std::move(impl)));
}

EpisodeClient::EpisodeClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EpisodeClient::~EpisodeClient() = default;

EpisodeRecord EpisodeClient::Run(const EpisodeSpec& spec) const {
  EpisodeRecord record;
  record.config = spec.config.name;
  record.family = spec.family;
  record.seed = spec.seed;
  record.split = spec.split;
  record.status = "ERROR";

  v1::ExecuteTaskRequest request;
  v1::SimEpisode* episode = request.mutable_sim_episode();
  episode->set_family(spec.family);
  episode->set_seed(spec.seed);
  episode->set_split(spec.split == "train" ? exs2d::arm::v1::TASK_SPLIT_TRAIN
                                           : exs2d::arm::v1::TASK_SPLIT_EVAL);
  v1::TaskOptions* options = request.mutable_options();
  options->set_mode(spec.config.mode == ExecutionMode::kSequential ? v1::EXECUTION_MODE_SEQUENTIAL
                                                                   : v1::EXECUTION_MODE_DUAL);
  options->set_allocation_mode(ToProto(spec.config.allocation));
  options->set_mask_mode(ToProto(spec.config.mask));
  options->set_infer_precedence(spec.config.infer_precedence);
  options->set_max_rounds(impl_->options.max_rounds);
  options->set_max_retries_per_subtask(impl_->options.max_retries);
  options->set_deadline_s(impl_->options.deadline_s);
  request.set_client_request_id(absl::StrCat(impl_->options.request_id_prefix, spec.config.name, "-",
                                             spec.family, "-", spec.split, "-", spec.seed));

  const absl::Time start = absl::Now();
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(start + absl::Seconds(impl_->options.deadline_s + 30.0)));
  std::unique_ptr<grpc::ClientReader<v1::ExecuteTaskResponse>> reader =
      impl_->stub->ExecuteTask(&context, request);
  v1::ExecuteTaskResponse response;
  while (reader->Read(&response)) {
    const v1::TaskEvent& event = response.event();
    if (record.task_id.empty()) record.task_id = event.task_id();
    switch (event.event_case()) {
      case v1::TaskEvent::kRoundPlanned: {
        const v1::RoundPlanned& planned = event.round_planned();
        if (planned.single_arm_fallback()) {
          ++record.fallback_rounds;
          const std::string& reason = planned.fallback_reason();
          if (!reason.empty() && std::find(record.fallback_reasons.begin(), record.fallback_reasons.end(),
                                           reason) == record.fallback_reasons.end()) {
            record.fallback_reasons.push_back(reason);
          }
        }
        break;
      }
      case v1::TaskEvent::kSubtaskRetried:
        if (std::find(record.retry_reasons.begin(), record.retry_reasons.end(),
                      event.subtask_retried().reason()) == record.retry_reasons.end()) {
          record.retry_reasons.push_back(event.subtask_retried().reason());
        }
        break;
      case v1::TaskEvent::kSubtaskFailed:
        record.subtask_failures.push_back(
            absl::StrCat(event.subtask_failed().subtask_id(), ": ", event.subtask_failed().reason()));
        break;
      case v1::TaskEvent::kFinished: {
        const v1::TaskFinished& finished = event.finished();
        const v1::TaskMetrics& m = finished.metrics();
        record.finished = true;
        record.status = StatusName(finished.status());
        record.status_message = finished.status_message();
        record.reward = m.reward();
        record.reward_available = m.reward_available();
        record.rounds = m.rounds();
        record.rounds_lower_bound = m.rounds_lower_bound();
        record.cost_m = m.cost_m();
        record.subtasks_total = m.subtasks_total();
        record.subtasks_done = m.subtasks_done();
        record.subtasks_failed = m.subtasks_failed();
        record.retries = m.retries();
        for (const v1::StageTime& t : m.stage_times()) record.stage_seconds[t.stage()] += t.seconds();
        record.wall_time_s = m.wall_time_s();
        record.motion_time_s = m.motion_time_s();
        break;
      }
      default:
        break;
    }
  }
  const grpc::Status status = reader->Finish();
  record.client_wall_s = absl::ToDoubleSeconds(absl::Now() - start);
  if (!status.ok()) {
    record.error = absl::StrCat(absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code())),
                                ": ", status.error_message());
  } else if (!record.finished) {
    record.error = "stream ended without TaskFinished";
  }
  return record;
}

}  // namespace exs2d::bench
