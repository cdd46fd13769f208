// A recording gRPC proxy put between the orchestrator and the arm gateway, so that a test can see what the
// orchestrator did to the cell and what state the arms were in at chosen moments.
//
// Every ArmGatewayService call is forwarded unchanged (deadline included) to the real gateway. Two calls do
// more, per world id:
//   - ExecuteRound: the upstream round is NOT cancelled when the orchestrator drops its stream; it runs until
//     it ends on its own or the gateway stops it (Stop, DeleteWorld). So "the round ended upstream" means the
//     gateway's motion loop has returned, and the test observes the orchestrator's explicit stop path, not
//     the gateway's stream watchdog. Each round's final per-arm outcomes and status are recorded.
//   - DeleteWorld: before forwarding, waits (bounded) until no round of that world is still running upstream,
//     then records ListArms of that world: the arm states just before the world is freed.
// Stop calls are counted and their responses (arm states after the stop) kept.
//
// Hold mode (HoldRoundsAtFirstProgress): after forwarding the first progress event of a round, the proxy
// stops reading that round's stream until a Stop (or DeleteWorld) for its world arrives; it then resumes and
// forwards the Stop (the sim holds its world lock for a whole round, so the Stop's answer, which carries the
// arm states, could not come while the round is frozen). The upstream
// channel has a small HTTP/2 flow-control window, so the gateway's motion loop soon blocks on its next
// progress write: the arms are frozen mid-trajectory. A DeleteWorld without a Stop releases the round too
// (it then runs to its end before the deletion is forwarded). A test can then act "while the arms move"
// without racing a simulation that runs faster than real time.
//
// Status codes: Start() returns INTERNAL when the server cannot bind. Forwarded calls return the gateway's
// status. Thread-safety: the server handles calls on gRPC threads; the accessors are thread-safe.
#ifndef EXS2D_TESTS_INTEGRATION_ARM_GATEWAY_PROXY_H_
#define EXS2D_TESTS_INTEGRATION_ARM_GATEWAY_PROXY_H_

#include <grpcpp/grpcpp.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"

namespace exs2d::integration {

// What the proxy saw for one world.
struct ProxiedWorld {
  int stop_requests = 0;                                          // Stop calls received
  int stop_calls = 0;                                             // Stop calls answered by the gateway
  std::vector<exs2d::common::v1::ArmState> arms_after_last_stop;  // the last Stop's response
  int rounds_started = 0;
  int rounds_in_flight = 0;
  std::vector<grpc::StatusCode> round_statuses;            // upstream status of each ended round
  std::vector<exs2d::arm::v1::RoundResult> round_results;  // result message of each ended round
  bool delete_requested = false;                           // DeleteWorld arrived (maybe not yet forwarded)
  bool deleted = false;
  bool snapshot_taken = false;
  grpc::Status snapshot_status;  // ListArms just before DeleteWorld
  std::vector<exs2d::common::v1::ArmState> arms_before_delete;
  bool rounds_ended_before_delete = true;                 // false when the bounded wait gave up
  int rounds_held = 0;                                    // hold mode: rounds frozen mid-motion
  bool holding = false;                                   // a round is frozen now
  std::vector<exs2d::common::v1::ArmState> arms_at_hold;  // the progress event it was held at
};

class ArmGatewayProxy final : public exs2d::arm::v1::ArmGatewayService::Service {
 public:
  static absl::StatusOr<std::unique_ptr<ArmGatewayProxy>> Start(const std::string& upstream_address);
  ~ArmGatewayProxy() override;

  // "127.0.0.1:<port>".
  const std::string& address() const { return address_; }
  // A copy of the record of `world_id` (empty record when never seen).
  ProxiedWorld World(const std::string& world_id) const;
  // See the header comment. Set before the rounds of interest start.
  void HoldRoundsAtFirstProgress(bool hold);
  // Blocks until a round is held (hold mode); its world id, or empty after `timeout`.
  std::string WaitForHeldRound(absl::Duration timeout) const;
  // Blocks until DeleteWorld(world_id) has been forwarded; false after `timeout`.
  bool WaitForDeletion(const std::string& world_id, absl::Duration timeout) const;

  grpc::Status ListArms(grpc::ServerContext* context, const exs2d::arm::v1::ListArmsRequest* request,
                        exs2d::arm::v1::ListArmsResponse* response) override;
  grpc::Status GetArmState(grpc::ServerContext* context, const exs2d::arm::v1::GetArmStateRequest* request,
                           exs2d::arm::v1::GetArmStateResponse* response) override;
  grpc::Status Capture(grpc::ServerContext* context, const exs2d::arm::v1::CaptureRequest* request,
                       exs2d::arm::v1::CaptureResponse* response) override;
  grpc::Status ExecuteRound(grpc::ServerContext* context, const exs2d::arm::v1::ExecuteRoundRequest* request,
                            grpc::ServerWriter<exs2d::arm::v1::ExecuteRoundResponse>* writer) override;
  grpc::Status Stop(grpc::ServerContext* context, const exs2d::arm::v1::StopRequest* request,
                    exs2d::arm::v1::StopResponse* response) override;
  grpc::Status ResetFault(grpc::ServerContext* context, const exs2d::arm::v1::ResetFaultRequest* request,
                          exs2d::arm::v1::ResetFaultResponse* response) override;
  grpc::Status GetCellModel(grpc::ServerContext* context, const exs2d::arm::v1::GetCellModelRequest* request,
                            exs2d::arm::v1::GetCellModelResponse* response) override;
  grpc::Status CreateWorld(grpc::ServerContext* context, const exs2d::arm::v1::CreateWorldRequest* request,
                           exs2d::arm::v1::CreateWorldResponse* response) override;
  grpc::Status DeleteWorld(grpc::ServerContext* context, const exs2d::arm::v1::DeleteWorldRequest* request,
                           exs2d::arm::v1::DeleteWorldResponse* response) override;
  grpc::Status ResetWorld(grpc::ServerContext* context, const exs2d::arm::v1::ResetWorldRequest* request,
                          exs2d::arm::v1::ResetWorldResponse* response) override;
  grpc::Status EvaluateWorld(grpc::ServerContext* context,
                             const exs2d::arm::v1::EvaluateWorldRequest* request,
                             exs2d::arm::v1::EvaluateWorldResponse* response) override;

 private:
  explicit ArmGatewayProxy(std::shared_ptr<grpc::Channel> upstream);

  std::unique_ptr<exs2d::arm::v1::ArmGatewayService::Stub> upstream_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  mutable absl::Mutex mutex_;
  std::map<std::string, ProxiedWorld> worlds_ ABSL_GUARDED_BY(mutex_);
  bool hold_rounds_ ABSL_GUARDED_BY(mutex_) = false;
};

}  // namespace exs2d::integration

#endif  // EXS2D_TESTS_INTEGRATION_ARM_GATEWAY_PROXY_H_
