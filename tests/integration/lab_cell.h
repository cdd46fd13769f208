// The lab cell as a test plays it (issue 15): deploy/cells/pro630_lab.yaml with its two arms' controllers
// replaced by fake Pro 630 controllers speaking the real TCP protocol, started at the cell file's park poses,
// and its camera by the `replay` driver on a recorded session folder. The hardware dry run and the hand-eye
// capture test both start the gateway on the cell file this writes.
//
// Start() returns INVALID_ARGUMENT when pro630_lab.yaml no longer has what is rewritten (the two controller
// ports 5001 and 5002, a camera.driver block, an arm without a park pose), whatever the fake controllers'
// Create returns, and INTERNAL when the cell file cannot be written.
//
// Thread-safety: one owner (the test fixture); the controllers are thread-safe.
#ifndef EXS2D_TESTS_INTEGRATION_LAB_CELL_H_
#define EXS2D_TESTS_INTEGRATION_LAB_CELL_H_

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"

namespace exs2d::integration {

struct FakeLabCellOptions {
  std::filesystem::path folder;         // Where lab_cell.yaml is written (required, must exist).
  std::filesystem::path session;        // The replay camera's recorded session folder (required).
  bool loop_replay = true;              // false: one frame per Capture, so a capture out of step runs out.
  double controller_time_scale = 20.0;  // The fake controllers move this many times faster than real ones.
};

class FakeLabCell {
 public:
  using Controller = ::exs2d::arm_gateway::elephant::testing::FakePro630Controller;

  static absl::StatusOr<std::unique_ptr<FakeLabCell>> Start(const FakeLabCellOptions& options);

  // The rewritten cell file, for EXS2D_ARM_GATEWAY_CELL.
  const std::string& cell_path() const { return cell_path_; }
  // The controllers in the cell file's arm order: [0] plays "left" (port 5001), [1] "right" (port 5002).
  Controller& controller(size_t index) const { return *controllers_.at(index); }

 private:
  FakeLabCell() = default;

  std::string cell_path_;
  std::vector<std::unique_ptr<Controller>> controllers_;
};

}  // namespace exs2d::integration

#endif  // EXS2D_TESTS_INTEGRATION_LAB_CELL_H_
