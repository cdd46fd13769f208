// The bench's chart: mean rounds (Steps) per family and macro-average, one bar per configuration, the
// two-arm rounds lower bound drawn as a dashed line over each group, value labels on the bars, axis, title
// and legend. Drawn with OpenCV (no plotting library); the main modes are charted when any was run,
// otherwise every configuration.
//
// Thread-safety: pure functions. Errors: WriteRoundsChart returns INVALID_ARGUMENT for a summary with no
// configuration and INTERNAL when the PNG cannot be written (OpenCV throws are caught here).
#ifndef EXS2D_TOOLS_BENCH_ROUNDS_CHART_H_
#define EXS2D_TOOLS_BENCH_ROUNDS_CHART_H_

#include <opencv2/core.hpp>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tools/bench/summary.h"

namespace exs2d::bench {

inline constexpr int kChartWidthPx = 1100;
inline constexpr int kChartHeightPx = 600;

// BGR color of a configuration's bars (fixed per name so every chart reads the same).
cv::Scalar ConfigColor(const std::string& config);

absl::StatusOr<cv::Mat> DrawRoundsChart(const Summary& summary, const std::string& title);

absl::Status WriteRoundsChart(const Summary& summary, const std::string& title, const std::string& path);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_ROUNDS_CHART_H_
