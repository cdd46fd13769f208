// exs2d_check_demos: checks an exs2d-demos dataset (common/demos/README.md) the way a trainer reads it.
//
//   build/bin/exs2d_check_demos --demos=/data/demos-100
//
// Exit codes: 0 valid (counts printed); 1 invalid (the error names the file, line and key); 2 bad flags.
#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "common/demos/dataset_check.h"

ABSL_FLAG(std::string, demos, "", "dataset folder");

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::string dir = absl::GetFlag(FLAGS_demos);
  if (dir.empty()) {
    std::fprintf(stderr, "exs2d_check_demos: --demos: required (the dataset folder)\n");
    return 2;
  }
  auto summary = exs2d::demos::CheckDataset(dir);
  if (!summary.ok()) {
    std::fprintf(stderr, "exs2d_check_demos: %s: INVALID: %s\n", dir.c_str(),
                 summary.status().ToString().c_str());
    return 1;
  }
  std::printf("%s: ok, %d episodes, %lld steps", dir.c_str(), summary->episodes,
              static_cast<long long>(summary->steps));
  for (const auto& [family, episodes] : summary->episodes_per_family) {
    std::printf("; %s %d", family.c_str(), episodes);
  }
  std::printf("\n");
  return 0;
}
