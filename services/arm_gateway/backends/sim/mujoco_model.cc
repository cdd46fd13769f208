#include "services/arm_gateway/backends/sim/mujoco_model.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace exs2d::arm_gateway::sim {
namespace {

ABSL_CONST_INIT absl::Mutex g_compiler_mutex(absl::kConstInit);
constexpr char kVirtualFileName[] = "exs2d_cell.xml";

// MuJoCo 2.2.2's box-box collider (mjc_BoxBox) now and then returns, next to the true contact points, a few
// points with an absurd depth between a small box and a much larger one: a kit piece's 2 cm stroke resting
// on the 5 mm kit plate got contacts 0.13-0.22 m deep (oracle replay assemble-kit, train seed 8, t = 22.644 s)
// and was launched at 3 m/s. The true points of the same pair were 1e-5 m deep. A contact deeper than the
// smaller half extent of either box cannot come from the 2 ms steps of this simulator (resting contacts sink
// about 0.1 mm, a pressed one under 1 mm), so those points are dropped and the true ones kept.
mjfCollision g_box_box_collider = nullptr;

int GuardedBoxBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const int n = g_box_box_collider(m, d, con, g1, g2, margin);
  const mjtNum* s1 = m->geom_size + 3 * g1;
  const mjtNum* s2 = m->geom_size + 3 * g2;
  const mjtNum max_depth = std::min({s1[0], s1[1], s1[2], s2[0], s2[1], s2[2]});
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (con[i].dist < -max_depth) continue;
    if (kept != i) con[kept] = con[i];
    ++kept;
  }
  return kept;
}

// mjCOLLISIONFUNC is MuJoCo's process-wide dispatch table; it is patched once, before the first model loads.
void InstallBoxBoxGuard() {
  static std::once_flag once;
  std::call_once(once, [] {
    g_box_box_collider = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    if (g_box_box_collider != nullptr) mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = GuardedBoxBox;
  });
}

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

}  // namespace

absl::StatusOr<MjModelPtr> LoadMjcfFromString(absl::string_view mjcf_xml) {
  if (mjcf_xml.empty()) return absl::InvalidArgumentError("mjcf: empty document");
  InstallBoxBoxGuard();
  // mjVFS holds fixed arrays of 2000 file names (about 2 MB): keep it off the stack.
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kVirtualFileName, static_cast<int>(mjcf_xml.size())) != 0) {
    return absl::InternalError("mjcf: cannot allocate the in-memory file");
  }
  const int index = mj_findFileVFS(vfs.get(), kVirtualFileName);
  if (index < 0) return absl::InternalError("mjcf: in-memory file not found");
  std::memcpy(vfs->filedata[index], mjcf_xml.data(), mjcf_xml.size());

  char error[1024] = {0};
  mjModel* model = nullptr;
  {
    absl::MutexLock lock(&g_compiler_mutex);
    model = mj_loadXML(kVirtualFileName, vfs.get(), error, sizeof(error));
  }
  if (model == nullptr) return absl::InvalidArgumentError(absl::StrCat("mjcf: ", error));
  return MjModelPtr(model);
}

}  // namespace exs2d::arm_gateway::sim
