// Locates repository files from a test (ctest runs with EXS2D_SOURCE_DIR set and the repo root as cwd).
#ifndef EXS2D_COMMON_ROBOT_TEST_TEST_PATHS_H_
#define EXS2D_COMMON_ROBOT_TEST_TEST_PATHS_H_

#include <cstdlib>
#include <string>

namespace exs2d::robot::testing {

inline std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr && root[0] != '\0' ? std::string(root) : std::string(".")) + "/" + relative;
}

inline std::string Pro630UrdfPath() { return SourcePath("deploy/robots/pro630.urdf"); }

}  // namespace exs2d::robot::testing

#endif  // EXS2D_COMMON_ROBOT_TEST_TEST_PATHS_H_
