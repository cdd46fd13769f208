// The `sim` arm backend: one MuJoCo SimWorld behind the gateway's ArmBackend / SimulatedWorld interface, and
// the factory that makes independent worlds (one per task, run in parallel). Episodes come from the benchmark
// task families (sim/tasks) through sim_task_episode.h; rewards from their evaluator.
//
// Conversions only: physics, suction and rendering are SimWorld's. Units and frames as in arm_backend.h.
// Thread-safety: as SimWorld (calls on one world are serialised by the world; EmergencyStop is lock-free).
// Status codes: those of arm_backend.h; ResetEpisode: INVALID_ARGUMENT "family: ..." for an unknown family;
// ResetFault: FAILED_PRECONDITION for an arm with an injected fault (SimWorldConfig::fault_injection; it lasts
// until ResetEpisode), after clearing the e-stop latch.
// Faults: an arm that faults in a round (fault injection) gets ArmOutcome::kFaulted with the fault's reason;
// GetArmStates reports faulted/fault_reason until the next ResetEpisode. GetArmStates never waits for a
// running round (SimWorld's snapshot; `moving` is true while an arm follows its trajectory).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_GATEWAY_SIM_BACKEND_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_GATEWAY_SIM_BACKEND_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/synchronization/mutex.h"
#include "common/cell/cell_config.h"
#include "services/arm_gateway/arm_backend.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "sim/tasks/episode.h"

namespace exs2d::arm_gateway {
// The simulation library's task families (sim/tasks), as the gateway's sim backend names them.
namespace tasks = ::exs2d::sim::tasks;
}  // namespace exs2d::arm_gateway

namespace exs2d::arm_gateway::sim {

class GatewaySimBackend final : public SimulatedWorld {
 public:
  static absl::StatusOr<std::unique_ptr<GatewaySimBackend>> Create(const SimWorldConfig& config,
                                                                  const tasks::Workspace& workspace);

  absl::string_view backend_name() const override { return "sim"; }
  absl::StatusOr<std::vector<ArmStatus>> GetArmStates() override;
  absl::StatusOr<CapturedFrame> Capture() override;
  absl::StatusOr<arm_gateway::RoundResult> ExecuteRound(const arm_gateway::RoundCommand& command,
                                                        const std::atomic<bool>& cancel,
                                                        const arm_gateway::ProgressCallback& progress) override;
  absl::Status EmergencyStop(absl::string_view reason) override;
  absl::Status ResetFault(absl::string_view arm) override;
  absl::StatusOr<EpisodeInfo> ResetEpisode(const std::string& family, uint64_t seed, bool eval_split) override;
  absl::StatusOr<EpisodeScore> Evaluate() override;
  absl::StatusOr<WorldTruth> GetTruth(const domain::Subtask* subtask) override;

  // The simulator behind this backend, for in-process tools that need its ground truth (the demonstration
  // recorder in tools/demos reads object poses for the scripted oracle). The gateway never calls it.
  SimWorld& world() { return *world_; }

 private:
  GatewaySimBackend(std::unique_ptr<SimWorld> world, tasks::Workspace workspace);
  std::vector<ArmStatus> ToStatus(const std::vector<ArmState>& states) const;

  std::unique_ptr<SimWorld> world_;
  tasks::Workspace workspace_;
  std::vector<SimArmInfo> arm_infos_;
  absl::Mutex mutex_;
  std::optional<tasks::Episode> episode_ ABSL_GUARDED_BY(mutex_);
  std::string stop_reason_ ABSL_GUARDED_BY(mutex_);
};

class GatewaySimWorldFactory final : public WorldFactory {
 public:
  GatewaySimWorldFactory(SimWorldConfig config, tasks::Workspace workspace)
      : config_(std::move(config)), workspace_(workspace) {}
  absl::StatusOr<std::unique_ptr<ArmBackend>> CreateWorld() override;

 private:
  SimWorldConfig config_;
  tasks::Workspace workspace_;
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_GATEWAY_SIM_BACKEND_H_
