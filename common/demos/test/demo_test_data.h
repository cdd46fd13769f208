// Synthetic demonstration data for the exs2d::common::demos tests: a dataset info, episode headers and steps
// with seeded random images (depth on the 0.1 mm grid, so a round trip is exact), and a temporary folder.
#ifndef EXS2D_COMMON_DEMOS_TEST_DEMO_TEST_DATA_H_
#define EXS2D_COMMON_DEMOS_TEST_DEMO_TEST_DATA_H_

#include <string>

#include "common/demos/demo_types.h"

namespace exs2d::demos::testing {

// A fresh, empty folder under the test's temporary directory (unique per call).
std::string FreshTempDir(const std::string& name);

DatasetInfo MakeInfo();
// 64x48 camera, a tilted camera pose, the workspace of deploy/cells/sim_default.yaml.
EpisodeHeader MakeHeader(const std::string& id, const std::string& family, uint64_t seed);
// Step `index` of an episode with that header; images seeded by (seed, index). Subtask "s<index+1>" whose
// predecessor is the previous step's subtask.
DemoStep MakeStep(const EpisodeHeader& header, int index);

// Writes and closes a dataset of two episodes ("ep_a": 3 steps, "ep_b": 2 steps) into `dir`.
void WriteSmallDataset(const std::string& dir);

}  // namespace exs2d::demos::testing

#endif  // EXS2D_COMMON_DEMOS_TEST_DEMO_TEST_DATA_H_
