// The task library's table rectangle (sim/tasks/episode.h's Workspace, which every object of a generated
// episode lies in) from the cell file's workspace: the task library reads no cell files, so the gateway, the
// tests and the tools that run episodes on a cell take the rectangle from it here. Workspace's own defaults
// are those of deploy/cells/sim_default.yaml, and sim_cell_config_test keeps them so.
//
// Thread-safety: a pure function.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TASK_WORKSPACE_OF_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TASK_WORKSPACE_OF_H_

#include "common/cell/cell_config.h"
#include "sim/tasks/episode.h"

namespace exs2d::arm_gateway::sim {

inline ::exs2d::sim::tasks::Workspace TaskWorkspaceOf(const cell::WorkspaceConfig& workspace) {
  return {workspace.x_min_m, workspace.x_max_m, workspace.y_min_m, workspace.y_max_m};
}

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TASK_WORKSPACE_OF_H_
