// Bridges the benchmark task families (sim/tasks) and the simulator: turns an episode's
// objects into simulator objects, resets a world to a (family, seed, split) episode, and reads the final
// object poses back in the form the episode evaluator scores.
//
// Frames: both sides use the world frame with each object's frame at the centre of its footprint's bottom
// (tasks/episode.h), so poses pass through unchanged. Colours: 8-bit sRGB / 255 (MuJoCo renders the value
// as given, so the rendered top face has exactly the palette colour).
// Thread-safety: pure functions; ResetWorldToTask locks the world like SimWorld::Reset.
// Errors: INVALID_ARGUMENT naming the bad object field; NOT_FOUND for an unknown family; the family's
// generation errors.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TASK_EPISODE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TASK_EPISODE_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/arm_gateway/backends/sim/sim_types.h"
#include "services/arm_gateway/backends/sim/sim_world.h"
#include "sim/tasks/episode.h"

namespace exs2d::arm_gateway {
// The simulation library's task families (sim/tasks), as the gateway's sim backend names them.
namespace tasks = ::exs2d::sim::tasks;
}  // namespace exs2d::arm_gateway

namespace exs2d::arm_gateway::sim {

absl::StatusOr<std::vector<SimObjectSpec>> SimObjectsFromEpisode(const tasks::Episode& episode);

// Final poses of every object, keyed by id (tasks::EvaluateEpisode input).
tasks::ObjectPoseMap ObjectPoseMapOf(const std::vector<ObjectState>& states);

// Generates the episode of `family` for (seed, split) in `workspace` and resets `world` to it (camera noise
// seeded with `seed` too). Returns the episode (instruction, DAG, goals) for the caller to keep.
absl::StatusOr<tasks::Episode> ResetWorldToTask(SimWorld& world, absl::string_view family, std::uint64_t seed,
                                                tasks::Split split, const tasks::Workspace& workspace);

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TASK_EPISODE_H_
