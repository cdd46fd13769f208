// The gRPC adapter of exs2d.arm.v1.ArmGatewayService: worlds, the safety layer in front of every motion, the
// watchdog, e-stop. The backend (sim, elephant, fake) does the rest behind arm_backend.h.
//
// Worlds: "" is the default world (the hardware cell, or the sim's first world). With a WorldFactory (the sim
// backend), CreateWorld makes independent worlds, up to max_worlds; without one, world RPCs are
// FAILED_PRECONDITION ("hardware cell"). Issue 17 point 4:
//   - a generated world id is "w<boot>-<n>": <boot> is 8 hex digits drawn once per process (random), so a
//     restarted gateway never hands out an id an earlier process gave ("w1" named two tasks);
//   - each world belongs to the client that created it: the bearer token's fingerprint when the call carries
//     one ("token:<16 hex>", never the token), else the peer's address without its port ("ipv4:127.0.0.1").
//     A client holds at most max_worlds_per_client worlds (RESOURCE_EXHAUSTED naming
//     sim.max_worlds_per_client); only the owner may delete a world (PERMISSION_DENIED otherwise);
//   - a world no RPC has named for world_idle_timeout_s (and not executing a round) is reaped: deleted as
//     DeleteWorld would, by a background thread every min(timeout / 4, 10 s), or by ReapIdleWorlds.
//
// ExecuteRound: the command is converted and checked by the TrajectoryValidator against the arms' current
// states before anything moves; one round at a time per world (a second gets FAILED_PRECONDITION). A watchdog
// polls the call: when the client cancels, disconnects or its deadline passes, the round's cancel flag is set
// and the backend stops the arms.
//
// Thread-safety: gRPC calls methods concurrently; the world map is guarded, each world serializes rounds.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_SERVICE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_SERVICE_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "common/cell/cell_model.h"
#include "common/metrics/metric_registry.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "services/arm_gateway/arm_backend.h"
#include "services/arm_gateway/safety/trajectory_validator.h"

namespace exs2d::arm_gateway {

struct GatewayOptions {
  std::string cell_id = "sim_default";
  std::string urdf_text;       // Served by GetCellModel.
  int max_worlds = 64;          // Sim: worlds alive at once.
  double progress_period_s = 0.1;  // Elapsed (shared clock) between two progress events.
  double watchdog_period_s = 0.005;
  int max_worlds_per_client = 32;       // Sim: worlds one client identity may hold at once (see above).
  double world_idle_timeout_s = 600.0;  // Sim: reap a world unused this long; 0 = never.
  // Tests: the world-id boot prefix (8 hex digits drawn at random when empty) and the clock of the reaper.
  std::string world_id_boot;
  std::function<absl::Time()> clock = [] { return absl::Now(); };
};

class ArmGatewayServiceImpl final : public arm::v1::ArmGatewayService::Service {
 public:
  ArmGatewayServiceImpl(std::shared_ptr<const cell::CellModel> cell, std::unique_ptr<ArmBackend> default_world,
                        std::unique_ptr<WorldFactory> factory, std::unique_ptr<TrajectoryValidator> validator,
                        GatewayOptions options);
  ~ArmGatewayServiceImpl() override;

  grpc::Status ListArms(grpc::ServerContext*, const arm::v1::ListArmsRequest*, arm::v1::ListArmsResponse*) override;
  grpc::Status GetArmState(grpc::ServerContext*, const arm::v1::GetArmStateRequest*,
                           arm::v1::GetArmStateResponse*) override;
  grpc::Status Capture(grpc::ServerContext*, const arm::v1::CaptureRequest*, arm::v1::CaptureResponse*) override;
  grpc::Status ExecuteRound(grpc::ServerContext*, const arm::v1::ExecuteRoundRequest*,
                            grpc::ServerWriter<arm::v1::ExecuteRoundResponse>*) override;
  grpc::Status Stop(grpc::ServerContext*, const arm::v1::StopRequest*, arm::v1::StopResponse*) override;
  grpc::Status ResetFault(grpc::ServerContext*, const arm::v1::ResetFaultRequest*,
                          arm::v1::ResetFaultResponse*) override;
  grpc::Status GetCellModel(grpc::ServerContext*, const arm::v1::GetCellModelRequest*,
                            arm::v1::GetCellModelResponse*) override;
  grpc::Status CreateWorld(grpc::ServerContext*, const arm::v1::CreateWorldRequest*,
                           arm::v1::CreateWorldResponse*) override;
  grpc::Status DeleteWorld(grpc::ServerContext*, const arm::v1::DeleteWorldRequest*,
                           arm::v1::DeleteWorldResponse*) override;
  grpc::Status ResetWorld(grpc::ServerContext*, const arm::v1::ResetWorldRequest*,
                          arm::v1::ResetWorldResponse*) override;
  grpc::Status EvaluateWorld(grpc::ServerContext*, const arm::v1::EvaluateWorldRequest*,
                             arm::v1::EvaluateWorldResponse*) override;
  grpc::Status GetWorldTruth(grpc::ServerContext*, const arm::v1::GetWorldTruthRequest*,
                             arm::v1::GetWorldTruthResponse*) override;

  // Deletes every world idle for longer than world_idle_timeout_s by options.clock (never the default world,
  // never one executing a round); returns how many. The background reaper calls it too.
  int ReapIdleWorlds();

  // Who a call comes from, for world ownership and quotas (see above).
  static std::string ClientIdentity(const grpc::ServerContext& context);

 private:
  struct World {
    std::unique_ptr<ArmBackend> backend;
    absl::Mutex round_mutex;
    std::string owner;  // ClientIdentity of its creator; empty for the default world.
    absl::Time last_used = absl::InfinitePast();  // Guarded by the service's mutex_.
  };

  absl::StatusOr<std::shared_ptr<World>> FindWorld(const std::string& world_id) const;
  absl::StatusOr<SimulatedWorld*> FindSimulatedWorld(const std::string& world_id,
                                                     std::shared_ptr<World>* holder) const;

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<WorldFactory> factory_;
  std::unique_ptr<TrajectoryValidator> validator_;
  GatewayOptions options_;
  std::map<std::string, std::vector<std::string>> joint_names_;

  mutable absl::Mutex mutex_;
  std::map<std::string, std::shared_ptr<World>> worlds_ ABSL_GUARDED_BY(mutex_);
  uint64_t next_world_ ABSL_GUARDED_BY(mutex_) = 1;
  std::string world_id_boot_;
  // CreateWorld calls between their quota check and their insertion, per owner (a quota holds under races).
  std::map<std::string, int> creating_ ABSL_GUARDED_BY(mutex_);
  absl::Notification stop_reaper_;
  std::thread reaper_;
  // exs2d_arm_gateway_worlds, read at scrape time; last so it goes before what it reads.
  metrics::GaugeCallbackHandle worlds_gauge_;
};

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_ARM_GATEWAY_SERVICE_H_
