#include "services/arm_gateway/backends/sim/mujoco_model.h"

#include <cstring>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace exs2d::arm_gateway::sim {
namespace {

ABSL_CONST_INIT absl::Mutex g_compiler_mutex(absl::kConstInit);
constexpr char kVirtualFileName[] = "exs2d_cell.xml";

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

}  // namespace

absl::StatusOr<MjModelPtr> LoadMjcfFromString(absl::string_view mjcf_xml) {
  if (mjcf_xml.empty()) return absl::InvalidArgumentError("mjcf: empty document");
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
