// exs2d_reachability_map: top-down reachability of a cell's workspace per arm (see reachability_map.h).
// Writes a PNG (one colour per cell: left only, right only, both, none) and prints coverage numbers.
// Exit code 1 when some workspace cell is reached by no arm or the band around y = 0 is not shared by every
// arm (--min_shared_band_m), so CI can guard a layout change.
//
//   exs2d_reachability_map [--cell=deploy/cells/sim_default.yaml] [--out=docs/reachability.png]
//                          [--cell_size_m=0.01] [--min_shared_band_m=0.05]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/cell/reachability_map.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace {

struct Flags {
  std::string cell = "deploy/cells/sim_default.yaml";
  std::string out = "docs/reachability.png";
  double cell_size_m = 0.01;
  double min_shared_band_m = 0.05;
};

bool ParseFlags(int argc, char** argv, Flags* flags) {
  for (int i = 1; i < argc; ++i) {
    const absl::string_view arg(argv[i]);
    auto value_of = [&arg](absl::string_view name) -> std::optional<std::string> {
      const std::string prefix = absl::StrFormat("--%s=", name);
      if (arg.substr(0, prefix.size()) == prefix) return std::string(arg.substr(prefix.size()));
      return std::nullopt;
    };
    if (auto v = value_of("cell")) {
      flags->cell = *v;
    } else if (auto v = value_of("out")) {
      flags->out = *v;
    } else if (auto v = value_of("cell_size_m")) {
      if (!absl::SimpleAtod(*v, &flags->cell_size_m)) return false;
    } else if (auto v = value_of("min_shared_band_m")) {
      if (!absl::SimpleAtod(*v, &flags->min_shared_band_m)) return false;
    } else {
      std::fprintf(stderr, "unknown argument: %s\n", argv[i]);
      return false;
    }
  }
  return true;
}

// Image: viewer behind the arms looking along +x; up = +x (far edge of the table), left = +y ("left" arm).
cv::Mat Render(const exs2d::cell::ReachabilityMap& map, const exs2d::cell::CellConfig& config) {
  constexpr int kScale = 8;
  constexpr int kLegend = 110;
  const cv::Scalar kNone(80, 80, 200);     // BGR: red-ish.
  const cv::Scalar kBoth(90, 170, 90);     // Green.
  const cv::Scalar kFirst(200, 140, 60);   // Blue: first arm only.
  const cv::Scalar kSecond(40, 150, 240);  // Orange: second arm only.
  cv::Mat image(map.rows * kScale + kLegend, map.cols * kScale, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t arms = map.arm_names.size();
  for (int row = 0; row < map.rows; ++row) {
    for (int col = 0; col < map.cols; ++col) {
      const size_t index = static_cast<size_t>(row) * map.cols + col;
      const bool first = arms > 0 && map.reachable[0][index];
      const bool second = arms > 1 && map.reachable[1][index];
      const cv::Scalar colour = first && second ? kBoth : first ? kFirst : second ? kSecond : kNone;
      const int x = (map.cols - 1 - col) * kScale;
      const int y = (map.rows - 1 - row) * kScale;
      cv::rectangle(image, cv::Rect(x, y, kScale, kScale), colour, cv::FILLED);
      if (arms > 0 && map.reachable_all_yaws[0][index] != map.reachable[0][index]) {
        cv::circle(image, cv::Point(x + kScale / 2, y + kScale / 2), 1, cv::Scalar(255, 255, 255), cv::FILLED);
      }
    }
  }
  // y = 0 line.
  const int zero_col = static_cast<int>(std::lround((0.0 - map.y0_m) / map.cell_size_m));
  if (zero_col >= 0 && zero_col < map.cols) {
    const int x = (map.cols - 1 - zero_col) * kScale + kScale / 2;
    cv::line(image, cv::Point(x, 0), cv::Point(x, map.rows * kScale), cv::Scalar(0, 0, 0), 1);
  }
  const int top = map.rows * kScale + 18;
  auto text = [&image](const std::string& s, int x, int y, const cv::Scalar& colour) {
    cv::putText(image, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
  };
  const std::string first_name = arms > 0 ? map.arm_names[0] : "-";
  const std::string second_name = arms > 1 ? map.arm_names[1] : "-";
  text(absl::StrFormat("%s top-down reachability (x %.2f..%.2f up, y %.2f..%.2f left), %.0f mm cells",
                       config.name, config.workspace.x_min_m, config.workspace.x_max_m, config.workspace.y_max_m,
                       config.workspace.y_min_m, map.cell_size_m * 1000),
       4, top, cv::Scalar(0, 0, 0));
  const std::pair<cv::Scalar, std::string> legend[] = {{kBoth, "both"},
                                                       {kFirst, first_name + " only"},
                                                       {kSecond, second_name + " only"},
                                                       {kNone, "none"}};
  int x = 4;
  for (const auto& [colour, label] : legend) {
    cv::rectangle(image, cv::Rect(x, top + 14, 14, 14), colour, cv::FILLED);
    text(label, x + 18, top + 26, cv::Scalar(0, 0, 0));
    x += 140;
  }
  text("white dot: reached at every height, but not with every tested yaw (" + first_name + ")", 4, top + 52,
       cv::Scalar(0, 0, 0));
  text("black line: y = 0", 4, top + 74, cv::Scalar(0, 0, 0));
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  if (!ParseFlags(argc, argv, &flags)) return 2;
  absl::StatusOr<exs2d::cell::CellConfig> config = exs2d::cell::LoadCellConfigFile(flags.cell);
  if (!config.ok()) {
    std::fprintf(stderr, "%s\n", config.status().ToString().c_str());
    return 2;
  }
  absl::StatusOr<std::unique_ptr<exs2d::cell::CellModel>> cell = exs2d::cell::CellModel::Create(*config);
  if (!cell.ok()) {
    std::fprintf(stderr, "%s\n", cell.status().ToString().c_str());
    return 2;
  }
  exs2d::cell::ReachabilityOptions options;
  options.cell_size_m = flags.cell_size_m;
  absl::StatusOr<exs2d::cell::ReachabilityMap> map = exs2d::cell::ComputeReachability(**cell, options);
  if (!map.ok()) {
    std::fprintf(stderr, "%s\n", map.status().ToString().c_str());
    return 2;
  }
  const exs2d::cell::ReachabilitySummary summary = exs2d::cell::SummarizeReachability(*map);
  std::printf("cell %s: %d x %d cells of %.0f mm over x [%.3f, %.3f] y [%.3f, %.3f]\n", config->name.c_str(),
              map->rows, map->cols, map->cell_size_m * 1000, config->workspace.x_min_m, config->workspace.x_max_m,
              config->workspace.y_min_m, config->workspace.y_max_m);
  std::printf("tip heights m:");
  for (double h : options.tip_heights_m) std::printf(" %.2f", h);
  std::printf("; yaws deg:");
  for (double y : options.yaws_rad) std::printf(" %.0f", y * 180.0 / M_PI);
  std::printf("; collision-checked: %s\n", options.check_collisions ? "self + table + obstacles" : "no");
  for (size_t a = 0; a < map->arm_names.size(); ++a) {
    std::printf("arm %-6s reaches %5.1f %% of cells (%5.1f %% with every yaw)\n", map->arm_names[a].c_str(),
                100 * summary.arm_fraction[a], 100 * summary.arm_all_yaws_fraction[a]);
  }
  std::printf("reached by at least one arm: %5.1f %%\n", 100 * summary.any_fraction);
  std::printf("reached by every arm:        %5.1f %%\n", 100 * summary.all_fraction);
  std::printf("shared band around y = 0: |y| <= %.3f m\n", summary.shared_band_half_width_m);

  const cv::Mat image = Render(*map, *config);
  if (!cv::imwrite(flags.out, image)) {
    std::fprintf(stderr, "cannot write %s\n", flags.out.c_str());
    return 2;
  }
  std::printf("wrote %s\n", flags.out.c_str());
  const bool full = summary.any_fraction >= 1.0;
  const bool band = summary.shared_band_half_width_m >= flags.min_shared_band_m;
  std::printf("verdict: every cell reachable by some arm: %s; shared band >= %.3f m: %s\n", full ? "yes" : "NO",
              flags.min_shared_band_m, band ? "yes" : "NO");
  return full && band ? 0 : 1;
}
