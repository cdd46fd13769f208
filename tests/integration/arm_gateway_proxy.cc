#include "tests/integration/arm_gateway_proxy.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::integration {
namespace {

namespace arm = exs2d::arm::v1;

constexpr int kMaxMessageBytes = 64 * 1024 * 1024;
// How long DeleteWorld waits for a round of its world to end upstream before it records the arms anyway.
constexpr absl::Duration kRoundEndBound = absl::Seconds(30);

std::unique_ptr<grpc::ClientContext> UpstreamContext(const grpc::ServerContext* server) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(server->deadline());
  return context;
}

}  // namespace

ArmGatewayProxy::ArmGatewayProxy(std::shared_ptr<grpc::Channel> upstream)
    : upstream_(arm::ArmGatewayService::NewStub(std::move(upstream))) {}

absl::StatusOr<std::unique_ptr<ArmGatewayProxy>> ArmGatewayProxy::Start(const std::string& upstream_address) {
  grpc::ChannelArguments arguments;
  // A small, fixed flow-control window: a round the proxy stops reading soon blocks the gateway (hold mode).
  arguments.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  arguments.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 1024);
  arguments.SetMaxReceiveMessageSize(kMaxMessageBytes);
  arguments.SetMaxSendMessageSize(kMaxMessageBytes);
  std::unique_ptr<ArmGatewayProxy> proxy(new ArmGatewayProxy(
      grpc::CreateCustomChannel(upstream_address, grpc::InsecureChannelCredentials(), arguments)));
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.SetMaxReceiveMessageSize(kMaxMessageBytes);
  builder.SetMaxSendMessageSize(kMaxMessageBytes);
  builder.RegisterService(proxy.get());
  proxy->server_ = builder.BuildAndStart();
  if (proxy->server_ == nullptr || port == 0) return absl::InternalError("arm gateway proxy: cannot bind");
  proxy->address_ = absl::StrCat("127.0.0.1:", port);
  return proxy;
}

ArmGatewayProxy::~ArmGatewayProxy() {
  if (server_ != nullptr) server_->Shutdown(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
}

ProxiedWorld ArmGatewayProxy::World(const std::string& world_id) const {
  absl::MutexLock lock(&mutex_);
  auto it = worlds_.find(world_id);
  return it == worlds_.end() ? ProxiedWorld{} : it->second;
}

void ArmGatewayProxy::HoldRoundsAtFirstProgress(bool hold) {
  absl::MutexLock lock(&mutex_);
  hold_rounds_ = hold;
}

std::string ArmGatewayProxy::WaitForHeldRound(absl::Duration timeout) const {
  absl::MutexLock lock(&mutex_);
  std::string held;
  auto any_held = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    for (const auto& [id, world] : worlds_) {
      if (world.holding) held = id;
    }
    return !held.empty();
  };
  mutex_.AwaitWithTimeout(absl::Condition(&any_held), timeout);
  return held;
}

bool ArmGatewayProxy::WaitForDeletion(const std::string& world_id, absl::Duration timeout) const {
  absl::MutexLock lock(&mutex_);
  auto deleted = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    auto it = worlds_.find(world_id);
    return it != worlds_.end() && it->second.deleted;
  };
  return mutex_.AwaitWithTimeout(absl::Condition(&deleted), timeout);
}

grpc::Status ArmGatewayProxy::ListArms(grpc::ServerContext* context, const arm::ListArmsRequest* request,
                                       arm::ListArmsResponse* response) {
  return upstream_->ListArms(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::GetArmState(grpc::ServerContext* context,
                                          const arm::GetArmStateRequest* request,
                                          arm::GetArmStateResponse* response) {
  return upstream_->GetArmState(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::Capture(grpc::ServerContext* context, const arm::CaptureRequest* request,
                                      arm::CaptureResponse* response) {
  return upstream_->Capture(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::ExecuteRound(grpc::ServerContext* context,
                                           const arm::ExecuteRoundRequest* request,
                                           grpc::ServerWriter<arm::ExecuteRoundResponse>* writer) {
  {
    absl::MutexLock lock(&mutex_);
    ProxiedWorld& world = worlds_[request->world_id()];
    ++world.rounds_started;
    ++world.rounds_in_flight;
  }
  // The upstream round is deliberately not tied to the downstream stream (see the header).
  grpc::ClientContext upstream_context;
  upstream_context.set_deadline(context->deadline());
  auto reader = upstream_->ExecuteRound(&upstream_context, *request);
  arm::ExecuteRoundResponse response;
  arm::RoundResult result;
  bool downstream_open = true;
  bool first_progress = true;
  while (reader->Read(&response)) {
    if (response.has_result()) result = response.result();
    if (downstream_open) downstream_open = writer->Write(response);
    if (!response.has_progress() || !first_progress) continue;
    first_progress = false;
    absl::MutexLock lock(&mutex_);
    if (!hold_rounds_) continue;
    ProxiedWorld& world = worlds_[request->world_id()];
    const int stops_before = world.stop_requests;
    ++world.rounds_held;
    world.holding = true;
    world.arms_at_hold.assign(response.progress().arms().begin(), response.progress().arms().end());
    // Frozen until the world is told to stop (bounded, so that a missing Stop shows as a failed test).
    auto released = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
      return world.stop_requests > stops_before || world.delete_requested;
    };
    mutex_.AwaitWithTimeout(absl::Condition(&released), kRoundEndBound);
    world.holding = false;
  }
  const grpc::Status status = reader->Finish();
  absl::MutexLock lock(&mutex_);
  ProxiedWorld& world = worlds_[request->world_id()];
  --world.rounds_in_flight;
  world.round_statuses.push_back(status.error_code());
  world.round_results.push_back(result);
  return status;
}

grpc::Status ArmGatewayProxy::Stop(grpc::ServerContext* context, const arm::StopRequest* request,
                                   arm::StopResponse* response) {
  {
    absl::MutexLock lock(&mutex_);
    ++worlds_[request->world_id()].stop_requests;
  }
  const grpc::Status status = upstream_->Stop(UpstreamContext(context).get(), *request, response);
  absl::MutexLock lock(&mutex_);
  ProxiedWorld& world = worlds_[request->world_id()];
  ++world.stop_calls;
  world.arms_after_last_stop.assign(response->arms().begin(), response->arms().end());
  return status;
}

grpc::Status ArmGatewayProxy::ResetFault(grpc::ServerContext* context, const arm::ResetFaultRequest* request,
                                         arm::ResetFaultResponse* response) {
  return upstream_->ResetFault(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::GetCellModel(grpc::ServerContext* context,
                                           const arm::GetCellModelRequest* request,
                                           arm::GetCellModelResponse* response) {
  return upstream_->GetCellModel(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::CreateWorld(grpc::ServerContext* context,
                                          const arm::CreateWorldRequest* request,
                                          arm::CreateWorldResponse* response) {
  return upstream_->CreateWorld(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::DeleteWorld(grpc::ServerContext*, const arm::DeleteWorldRequest* request,
                                          arm::DeleteWorldResponse* response) {
  const std::string& id = request->world_id();
  bool rounds_ended = false;
  {
    absl::MutexLock lock(&mutex_);
    worlds_[id].delete_requested = true;
    auto idle = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) { return worlds_[id].rounds_in_flight == 0; };
    rounds_ended = mutex_.AwaitWithTimeout(absl::Condition(&idle), kRoundEndBound);
  }
  arm::ListArmsRequest list;
  list.set_world_id(id);
  arm::ListArmsResponse arms;
  // Own deadlines: the caller's may have passed while this call waited for the round.
  grpc::ClientContext snapshot_context;
  snapshot_context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  const grpc::Status snapshot = upstream_->ListArms(&snapshot_context, list, &arms);
  {
    absl::MutexLock lock(&mutex_);
    ProxiedWorld& world = worlds_[id];
    world.snapshot_taken = true;
    world.snapshot_status = snapshot;
    world.arms_before_delete.assign(arms.arms().begin(), arms.arms().end());
    world.rounds_ended_before_delete = rounds_ended;
  }
  grpc::ClientContext delete_context;
  delete_context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  const grpc::Status status = upstream_->DeleteWorld(&delete_context, *request, response);
  absl::MutexLock lock(&mutex_);
  worlds_[id].deleted = true;
  return status;
}

grpc::Status ArmGatewayProxy::ResetWorld(grpc::ServerContext* context, const arm::ResetWorldRequest* request,
                                         arm::ResetWorldResponse* response) {
  return upstream_->ResetWorld(UpstreamContext(context).get(), *request, response);
}

grpc::Status ArmGatewayProxy::EvaluateWorld(grpc::ServerContext* context,
                                            const arm::EvaluateWorldRequest* request,
                                            arm::EvaluateWorldResponse* response) {
  return upstream_->EvaluateWorld(UpstreamContext(context).get(), *request, response);
}

}  // namespace exs2d::integration
