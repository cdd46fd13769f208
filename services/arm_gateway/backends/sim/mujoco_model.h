// Owning handles for MuJoCo's C objects and loading a model from MJCF text held in memory.
//
// Thread-safety: LoadMjcfFromString may be called from any thread; MuJoCo's XML compiler keeps a global
// "last model" (for mj_saveLastXML), so calls are serialized by a process-wide mutex. A loaded mjModel and
// its mjData belong to one world and are not shared.
// The first load also guards MuJoCo's box-box collider (process-wide): contact points deeper than the smaller
// half extent of the two boxes, which MuJoCo 2.2.2 sometimes returns between a small box and a large one,
// are dropped (see mujoco_model.cc).
// Errors: INVALID_ARGUMENT carrying MuJoCo's compiler message when the MJCF does not compile.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MUJOCO_MODEL_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MUJOCO_MODEL_H_

#include <memory>

#include <mujoco/mujoco.h>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::arm_gateway::sim {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

absl::StatusOr<MjModelPtr> LoadMjcfFromString(absl::string_view mjcf_xml);

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_MUJOCO_MODEL_H_
