// exs2d_record_demos: records single-arm demonstrations of the simulated cell's scripted oracle into an
// exs2d-demos dataset (common/demos/README.md). See tools/demos/README.md.
//
//   build/bin/exs2d_record_demos --family=all --demos=100 --seed_start=1 --out=/data/demos-100 --jobs=2
//
// Exit codes: 0 when every family got --demos episodes; 1 when a family ran out of attempts (the dataset is
// still closed and valid, with fewer episodes); 2 for bad flags or a failure (no valid dataset).
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/demos/dataset_check.h"
#include "common/demos/demo_writer.h"
#include "sim/tasks/task_registry.h"
#include "tools/demos/demo_recorder.h"

ABSL_FLAG(std::string, family, "all",
          "task family (stack-blocks-in-zone, blocks-in-bowls, symmetric-letters, "
          "assemble-kit), a comma-separated list, or all");
ABSL_FLAG(int, demos, 1, "demonstrations per family (successful episodes)");
ABSL_FLAG(uint64_t, seed_start, 1, "first episode seed; seeds seed_start, seed_start+1, ... per family");
ABSL_FLAG(std::string, split, "train", "train (eval only with --allow_eval_split)");
ABSL_FLAG(bool, allow_eval_split, false,
          "record the evaluation split anyway (it leaks test scenes into training)");
ABSL_FLAG(std::string, out, "", "dataset folder to create (must not exist or be empty)");
ABSL_FLAG(std::string, cell_file, "deploy/cells/sim_default.yaml",
          "cell file, as the arm gateway's `cell` key");
ABSL_FLAG(int, jobs, 1, "simulated worlds recording in parallel (1..16)");
ABSL_FLAG(int, max_attempts, 0, "seeds tried per family at most (0: demos + max(demos, 10))");
ABSL_FLAG(double, camera_noise_color, 0.0,
          "Gaussian colour noise sigma (0..255), as the gateway's sim option");
ABSL_FLAG(double, camera_noise_depth_m, 0.0, "Gaussian depth noise sigma (m), as the gateway's sim option");
ABSL_FLAG(bool, check, true, "read the whole dataset back with the checker after writing it");

namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "exs2d_record_demos: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> command_line(argv, argv + argc);
  absl::ParseCommandLine(argc, argv);
  using namespace exs2d;
  demos::RecorderOptions options;
  const std::string family = absl::GetFlag(FLAGS_family);
  if (family == "all") {
    options.families = sim::tasks::TaskFamilyNames();
  } else {
    std::vector<std::string> families = absl::StrSplit(family, ',', absl::SkipEmpty());
    options.families = families;
  }
  options.demos_per_family = absl::GetFlag(FLAGS_demos);
  options.seed_start = absl::GetFlag(FLAGS_seed_start);
  options.split = absl::GetFlag(FLAGS_split);
  options.allow_eval_split = absl::GetFlag(FLAGS_allow_eval_split);
  options.cell_file = absl::GetFlag(FLAGS_cell_file);
  options.jobs = absl::GetFlag(FLAGS_jobs);
  options.max_attempts_per_family = absl::GetFlag(FLAGS_max_attempts);
  options.camera_noise_color = absl::GetFlag(FLAGS_camera_noise_color);
  options.camera_noise_depth_m = absl::GetFlag(FLAGS_camera_noise_depth_m);
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) return Fail("--out: required (the dataset folder to create)");

  auto recorder = demos::DemoRecorder::Create(options);
  if (!recorder.ok()) return Fail(std::string(recorder.status().message()));
  auto writer =
      demos::DemoWriter::Create(out, (*recorder)->MakeDatasetInfo(absl::StrJoin(command_line, " ")));
  if (!writer.ok()) return Fail(std::string(writer.status().message()));
  auto report = (*recorder)->Record(**writer, [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  });
  if (!report.ok())
    return Fail(absl::StrCat(report.status().message(), " (", out, " is left without dataset.json)"));
  absl::Status closed = (*writer)->Close();
  if (!closed.ok()) return Fail(std::string(closed.message()));

  std::printf("\n%-22s %8s %7s %5s %13s %11s %10s %9s %9s %9s  %s\n", "family", "recorded", "skipped",
              "steps", "seeds", "wall s/demo", "CPU s/demo", "capture s", "oracle s", "write s",
              "skipped seeds");
  bool short_family = false;
  for (const demos::FamilyReport& f : report->families) {
    short_family |= f.recorded < options.demos_per_family;
    const double n = f.recorded > 0 ? f.recorded : 1;
    std::printf("%-22s %8d %7d %5lld %6llu..%-6llu %11.2f %10.2f %9.2f %9.2f %9.2f  %s\n", f.family.c_str(),
                f.recorded, f.skipped, static_cast<long long>(f.steps),
                static_cast<unsigned long long>(f.first_seed), static_cast<unsigned long long>(f.last_seed),
                f.wall_s / n, f.cpu_s / n, f.capture_s / n, f.demonstrator_s / n, f.write_s / n,
                f.skipped_seeds.empty() ? "-" : absl::StrJoin(f.skipped_seeds, ",").c_str());
  }
  std::printf(
      "(per recorded demonstration; capture = Capture + conversion + truth + reward, oracle = the "
      "demonstrator's planning and physics, write = PNG encoding and files)\n");
  int skipped = 0;
  for (const demos::FamilyReport& f : report->families) skipped += f.skipped;
  std::printf(
      "%d episodes (%lld steps) written to %s in %.1f s with %d job(s); %d episode(s) skipped because the "
      "oracle replay did not reach reward >= 0.99\n",
      (*writer)->episodes_written(), static_cast<long long>((*writer)->steps_written()), out.c_str(),
      report->wall_s, options.jobs, skipped);
  if (absl::GetFlag(FLAGS_check)) {
    auto checked = demos::CheckDataset(out);
    if (!checked.ok())
      return Fail(absl::StrCat("the written dataset fails the check: ", checked.status().message()));
    std::printf("check: ok (%d episodes, %lld steps read back)\n", checked->episodes,
                static_cast<long long>(checked->steps));
  }
  if (short_family) {
    std::fprintf(stderr,
                 "exs2d_record_demos: a family got fewer than --demos=%d episodes (raise --max_attempts)\n",
                 options.demos_per_family);
    return 1;
  }
  return 0;
}
