#include "tools/bench/rounds_chart.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "tools/bench/markdown_report.h"

namespace exs2d::bench {
namespace {

constexpr int kLeft = 70, kRight = 20, kTop = 60, kBottom = 100;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kText(40, 40, 40), kWhite(255, 255, 255);
const cv::Scalar kPhysicalBound(40, 39, 214);  // BGR: red.

void Text(cv::Mat& image, const std::string& text, cv::Point origin, double scale, const cv::Scalar& color,
          int thickness = 1) {
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline).width;
}

void DashedLine(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& color, int thickness) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  constexpr double kDash = 6.0;
  for (double s = 0.0; s < length; s += 2 * kDash) {
    const double e = std::min(length, s + kDash);
    cv::Point p0(a.x + static_cast<int>((b.x - a.x) * s / length),
                 a.y + static_cast<int>((b.y - a.y) * s / length));
    cv::Point p1(a.x + static_cast<int>((b.x - a.x) * e / length),
                 a.y + static_cast<int>((b.y - a.y) * e / length));
    cv::line(image, p0, p1, color, thickness, cv::LINE_AA);
  }
}

// A tick step of 1, 2 or 5 x 10^k giving at most 8 ticks up to `max`.
double NiceStep(double max) {
  const double raw = max / 8.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

}  // namespace

cv::Scalar ConfigColor(const std::string& config) {
  // Tableau palette (BGR), as the demo's timelines.
  if (config == "sequential") return {172, 176, 186};
  if (config == "dual_paper_greedy") return {43, 142, 242};
  if (config == "dual_optimal") return {167, 121, 78};
  if (config == "no_mask") return {79, 169, 89};
  if (config == "fixed_mask") return {89, 87, 255};
  if (config == "no_precedence") return {161, 122, 176};
  if (config == "fixed_allocation") return {178, 183, 118};
  if (config == "infer_precedence") return {95, 117, 156};
  return {72, 201, 237};
}

absl::StatusOr<cv::Mat> DrawRoundsChart(const Summary& summary, const std::string& title) {
  std::vector<const ConfigSummary*> charted;
  for (const ConfigSummary& c : summary.configs) {
    if (c.config.role == ConfigRole::kMainMode) charted.push_back(&c);
  }
  if (charted.empty()) {
    for (const ConfigSummary& c : summary.configs) charted.push_back(&c);
  }
  if (charted.empty()) return absl::InvalidArgumentError("rounds chart: the summary has no configuration");

  // Groups: each family, then the macro-average. Values: mean rounds per configuration; bound from the first
  // dual configuration with one (dual_optimal preferred), as every configuration runs the same episodes.
  struct Group {
    std::string label;
    std::vector<double> values;  // Per charted configuration; < 0 when absent.
    double bound = 0.0;          // DAG-only.
    double physical = 0.0;       // Physical bound; 0 when the records have none.
  };
  const ConfigSummary* bound_source = nullptr;
  for (const ConfigSummary* c : charted) {
    if (c->config.mode == ExecutionMode::kDual && c->macro.mean_lower_bound > 0 &&
        (bound_source == nullptr || c->config.name == "dual_optimal")) {
      bound_source = c;
    }
  }
  std::vector<Group> groups;
  for (const std::string& family : summary.families) {
    Group g;
    g.label = FamilyLabel(family);
    for (const ConfigSummary* c : charted) {
      const GroupStats* s = summary.Find(c->config.name, family);
      g.values.push_back(s != nullptr && s->finished > 0 ? s->mean_rounds : -1.0);
    }
    if (bound_source != nullptr) {
      const GroupStats* s = summary.Find(bound_source->config.name, family);
      if (s != nullptr) g.bound = s->mean_lower_bound;
      if (s != nullptr && s->finished > 0 && s->physical_bounded == s->finished)
        g.physical = s->mean_physical_bound;
    }
    groups.push_back(std::move(g));
  }
  Group macro;
  macro.label = "macro-average";
  for (const ConfigSummary* c : charted) macro.values.push_back(c->macro.mean_rounds);
  if (bound_source != nullptr) {
    macro.bound = bound_source->macro.mean_lower_bound;
    macro.physical = bound_source->macro.mean_physical_bound;
  }
  const bool any_physical =
      std::any_of(groups.begin(), groups.end(), [](const Group& g) { return g.physical > 0; });
  groups.push_back(std::move(macro));

  double max_value = 1.0;
  for (const Group& g : groups) {
    for (double v : g.values) max_value = std::max(max_value, v);
    max_value = std::max(max_value, std::max(g.bound, g.physical));
  }
  const double step = NiceStep(max_value * 1.15);
  const double axis_max = step * std::ceil(max_value * 1.15 / step);

  try {
    cv::Mat image(kChartHeightPx, kChartWidthPx, CV_8UC3, kWhite);
    const int plot_w = kChartWidthPx - kLeft - kRight;
    const int plot_h = kChartHeightPx - kTop - kBottom;
    const int base_y = kTop + plot_h;
    auto y_of = [&](double v) { return base_y - static_cast<int>(std::lround(v / axis_max * plot_h)); };

    Text(image, title, {kLeft, 30}, 0.7, kBlack, 2);
    // Grid and y axis.
    for (double v = 0.0; v <= axis_max + 1e-9; v += step) {
      const int y = y_of(v);
      cv::line(image, {kLeft, y}, {kLeft + plot_w, y}, kGrid, 1);
      const std::string label = step < 1.0 ? absl::StrFormat("%.1f", v) : absl::StrFormat("%.0f", v);
      Text(image, label, {kLeft - 10 - TextWidth(label, 0.45), y + 5}, 0.45, kText);
    }
    cv::line(image, {kLeft, kTop}, {kLeft, base_y}, kBlack, 1);
    cv::line(image, {kLeft, base_y}, {kLeft + plot_w, base_y}, kBlack, 1);
    // Rotated y label is not available in putText: write it horizontally above the axis.
    Text(image, "rounds (Steps)", {8, kTop - 12}, 0.45, kText);

    const int group_w = plot_w / static_cast<int>(groups.size());
    const int bar_w = std::max(6, std::min(48, (group_w - 24) / static_cast<int>(charted.size())));
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      const Group& g = groups[gi];
      const int group_x = kLeft + static_cast<int>(gi) * group_w;
      const int bars_w = bar_w * static_cast<int>(charted.size());
      const int x0 = group_x + (group_w - bars_w) / 2;
      for (size_t ci = 0; ci < charted.size(); ++ci) {
        if (g.values[ci] < 0) continue;
        const int x = x0 + static_cast<int>(ci) * bar_w;
        const int y = y_of(g.values[ci]);
        cv::rectangle(image, {x + 2, y}, {x + bar_w - 2, base_y}, ConfigColor(charted[ci]->config.name),
                      cv::FILLED);
        const std::string value = absl::StrFormat("%.2f", g.values[ci]);
        const double scale = bar_w >= 36 ? 0.42 : 0.32;
        Text(image, value, {x + (bar_w - TextWidth(value, scale)) / 2, y - 5}, scale, kText);
      }
      if (g.bound > 0) {
        const int y = y_of(g.bound);
        DashedLine(image, {x0 - 6, y}, {x0 + bars_w + 6, y}, kBlack, 2);
      }
      if (g.physical > 0) {
        const int y = y_of(g.physical);
        DashedLine(image, {x0 - 6, y}, {x0 + bars_w + 6, y}, kPhysicalBound, 2);
      }
      double scale = 0.45;
      while (scale > 0.3 && TextWidth(g.label, scale) > group_w - 6) scale -= 0.03;
      Text(image, g.label, {group_x + (group_w - TextWidth(g.label, scale)) / 2, base_y + 22}, scale, kBlack);
    }

    // Legend: one swatch per configuration, then the bound.
    int lx = kLeft, ly = base_y + 56;
    auto legend_item = [&](const std::string& text, const cv::Scalar& color, bool dashed) {
      const int item_w = 30 + TextWidth(text, 0.45) + 24;
      if (lx + item_w > kChartWidthPx - kRight) {
        lx = kLeft;
        ly += 26;
      }
      if (dashed) {
        DashedLine(image, {lx, ly - 5}, {lx + 22, ly - 5}, color, 2);
      } else {
        cv::rectangle(image, {lx, ly - 12}, {lx + 22, ly + 2}, color, cv::FILLED);
      }
      Text(image, text, {lx + 30, ly}, 0.45, kBlack);
      lx += item_w;
    };
    for (const ConfigSummary* c : charted) legend_item(c->config.label, ConfigColor(c->config.name), false);
    if (bound_source != nullptr) legend_item("rounds lower bound, DAG only", kBlack, true);
    if (any_physical) legend_item("physical bound (each arm's reach)", kPhysicalBound, true);
    return image;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("rounds chart: OpenCV: ", e.what()));
  }
}

absl::Status WriteRoundsChart(const Summary& summary, const std::string& title, const std::string& path) {
  absl::StatusOr<cv::Mat> image = DrawRoundsChart(summary, title);
  if (!image.ok()) return image.status();
  try {
    if (!cv::imwrite(path, *image))
      return absl::InternalError(absl::StrCat("rounds chart: cannot write ", path));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("rounds chart: writing ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::bench
