// Runs a fuzz target's LLVMFuzzerTestOneInput over every file of its seed corpus (tests/fuzz/corpus/<name>,
// given by EXS2D_FUZZ_CORPUS) and over every regression input under tests/fuzz/regressions/<name>, in the
// ordinary (gcc) build: the fuzz targets compile and their seeds and past crashes run in every ctest run.
// The fuzzing itself is tools/fuzz.sh (clang, libFuzzer).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

int RunDirectory(const std::filesystem::path& dir) {
  int runs = 0;
  if (!std::filesystem::is_directory(dir)) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream file(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << file.rdbuf();
    const std::string input = bytes.str();
    SCOPED_TRACE(entry.path().string());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(input.data()), input.size());
    ++runs;
  }
  return runs;
}

TEST(CorpusReplayTest, EverySeedAndRegressionInputRunsCleanly) {
  const char* corpus = std::getenv("EXS2D_FUZZ_CORPUS");
  ASSERT_NE(corpus, nullptr) << "EXS2D_FUZZ_CORPUS is not set";
  const std::filesystem::path seeds(corpus);
  const std::filesystem::path regressions =
      seeds.parent_path().parent_path() / "regressions" / seeds.filename();
  const int seed_runs = RunDirectory(seeds);
  EXPECT_GT(seed_runs, 0) << "no seed in " << seeds;
  const int regression_runs = RunDirectory(regressions);
  std::printf("[fuzz replay] %s: %d seeds, %d regression inputs\n", seeds.filename().c_str(), seed_runs,
              regression_runs);
}

}  // namespace
