// The few-shot curve (issue 14 point 5): SR against the number of single-arm demonstrations the learned
// grounder was trained on, per family and macro-average, from several finished bench runs (one per
// demonstration count, each an episodes.jsonl). Output: a JSON document, a markdown table and a PNG line
// chart (x: demonstrations per family on a log scale, y: SR 0-100), drawn with OpenCV like rounds_chart.h.
//
//   exs2d_bench --fewshot=1:out/fs1,10:out/fs10,100:out/fs100 --out=results/bench-fewshot
//
// SR is the paper's (mean partial-credit reward x 100, summary.h); the strict success share is beside it in
// the JSON and the table. One configuration is read from every run (dual_optimal unless told otherwise).
//
// Thread-safety: pure functions. Errors: ParseFewShotSpec: INVALID_ARGUMENT naming the bad entry;
// ComputeFewShot: INVALID_ARGUMENT when a run has no episode of the configuration; DrawFewShotChart:
// INTERNAL for an OpenCV failure (caught here).
#ifndef EXS2D_TOOLS_BENCH_FEWSHOT_H_
#define EXS2D_TOOLS_BENCH_FEWSHOT_H_

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"
#include "tools/bench/episode_record.h"

namespace exs2d::bench {

struct FewShotRunSpec {
  int demonstrations = 0;  // Per family, as the grounder was trained.
  std::string dir;         // A finished bench run's output folder (holds episodes.jsonl).
};

// "1:DIR1,10:DIR2,100:DIR3" → specs sorted by demonstrations. INVALID_ARGUMENT ("--fewshot: ...") for an
// entry without ':', a count that is not a positive integer, an empty folder or a repeated count.
absl::StatusOr<std::vector<FewShotRunSpec>> ParseFewShotSpec(absl::string_view spec);

struct FewShotFigure {
  int episodes = 0;
  double sr = 0.0;                  // The paper's SR.
  double strict_success_pct = 0.0;  // Reward >= 0.99.
};

struct FewShotPoint {
  int demonstrations = 0;
  std::string dir;
  std::string grounder;                          // As the records name it ("" when unrecorded or mixed).
  std::map<std::string, FewShotFigure> family;   // By family.
  FewShotFigure macro;                           // Mean over the families present.
};

struct FewShotCurve {
  std::string config;                 // e.g. "dual_optimal".
  std::vector<std::string> families;  // Families present in any run, in `family_order` order.
  std::vector<FewShotPoint> points;   // By demonstrations.
};

// `records[i]` are the episodes of `runs[i]`. Families follow `family_order`; one present in no run is left
// out.
absl::StatusOr<FewShotCurve> ComputeFewShot(const std::vector<FewShotRunSpec>& runs,
                                            const std::vector<std::vector<EpisodeRecord>>& records,
                                            const std::string& config,
                                            const std::vector<std::string>& family_order);

nlohmann::json FewShotToJson(const FewShotCurve& curve);
std::string FewShotMarkdown(const FewShotCurve& curve);
absl::StatusOr<cv::Mat> DrawFewShotChart(const FewShotCurve& curve);
absl::Status WriteFewShotChart(const FewShotCurve& curve, const std::string& path);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_FEWSHOT_H_
