#include "tools/bench/fewshot.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "tools/bench/markdown_report.h"
#include "tools/bench/paper_tables.h"

namespace exs2d::bench {
namespace {

constexpr int kWidth = 980, kHeight = 560, kLeft = 70, kRight = 270, kTop = 60, kBottom = 70;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kText(40, 40, 40), kWhite(255, 255, 255);

// Tableau (BGR) per family, black for the macro-average.
cv::Scalar FamilyColor(size_t index) {
  static const cv::Scalar colors[] = {{167, 121, 78}, {43, 142, 242}, {89, 87, 255}, {79, 169, 89},
                                      {161, 122, 176}, {178, 183, 118}};
  return colors[index % (sizeof(colors) / sizeof(colors[0]))];
}

void Text(cv::Mat& image, const std::string& text, cv::Point origin, double scale, const cv::Scalar& color,
          int thickness = 1) {
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
}

FewShotFigure Figure(const std::vector<const EpisodeRecord*>& records) {
  FewShotFigure f;
  f.episodes = static_cast<int>(records.size());
  if (records.empty()) return f;
  double reward = 0.0;
  int successes = 0;
  for (const EpisodeRecord* r : records) {
    reward += r->PartialReward();
    successes += r->Success() ? 1 : 0;
  }
  f.sr = 100.0 * reward / f.episodes;
  f.strict_success_pct = 100.0 * successes / f.episodes;
  return f;
}

}  // namespace

absl::StatusOr<std::vector<FewShotRunSpec>> ParseFewShotSpec(absl::string_view spec) {
  std::vector<FewShotRunSpec> runs;
  std::set<int> seen;
  for (absl::string_view entry : absl::StrSplit(spec, ',', absl::SkipWhitespace())) {
    entry = absl::StripAsciiWhitespace(entry);
    const size_t colon = entry.find(':');
    if (colon == absl::string_view::npos) {
      return absl::InvalidArgumentError(
          absl::StrCat("--fewshot: entry '", entry, "' is not DEMONSTRATIONS:DIR"));
    }
    FewShotRunSpec run;
    if (!absl::SimpleAtoi(entry.substr(0, colon), &run.demonstrations) || run.demonstrations < 1) {
      return absl::InvalidArgumentError(absl::StrCat("--fewshot: entry '", entry,
                                                     "': demonstrations must be a positive integer"));
    }
    run.dir = std::string(absl::StripAsciiWhitespace(entry.substr(colon + 1)));
    if (run.dir.empty()) return absl::InvalidArgumentError(absl::StrCat("--fewshot: entry '", entry, "': no folder"));
    if (!seen.insert(run.demonstrations).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("--fewshot: demonstrations ", run.demonstrations, " given twice"));
    }
    runs.push_back(std::move(run));
  }
  if (runs.empty()) return absl::InvalidArgumentError("--fewshot: no run given");
  std::sort(runs.begin(), runs.end(),
            [](const FewShotRunSpec& a, const FewShotRunSpec& b) { return a.demonstrations < b.demonstrations; });
  return runs;
}

absl::StatusOr<FewShotCurve> ComputeFewShot(const std::vector<FewShotRunSpec>& runs,
                                            const std::vector<std::vector<EpisodeRecord>>& records,
                                            const std::string& config,
                                            const std::vector<std::string>& family_order) {
  if (runs.size() != records.size()) return absl::InvalidArgumentError("few-shot: one record list per run");
  FewShotCurve curve;
  curve.config = config;
  std::set<std::string> present;
  for (size_t i = 0; i < runs.size(); ++i) {
    FewShotPoint point;
    point.demonstrations = runs[i].demonstrations;
    point.dir = runs[i].dir;
    std::set<std::string> grounders;
    std::map<std::string, std::vector<const EpisodeRecord*>> by_family;
    for (const EpisodeRecord& r : records[i]) {
      if (r.config != config) continue;
      by_family[r.family].push_back(&r);
      grounders.insert(r.grounder);
    }
    if (by_family.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("--fewshot: ", runs[i].dir, " has no episode of configuration '",
                                                     config, "'"));
    }
    if (grounders.size() == 1) point.grounder = *grounders.begin();
    int families = 0;
    for (const std::string& family : family_order) {
      auto it = by_family.find(family);
      if (it == by_family.end()) continue;
      present.insert(family);
      FewShotFigure f = Figure(it->second);
      point.macro.episodes += f.episodes;
      point.macro.sr += f.sr;
      point.macro.strict_success_pct += f.strict_success_pct;
      ++families;
      point.family[family] = f;
    }
    if (families > 0) {
      point.macro.sr /= families;
      point.macro.strict_success_pct /= families;
    }
    curve.points.push_back(std::move(point));
  }
  for (const std::string& family : family_order) {
    if (present.count(family)) curve.families.push_back(family);
  }
  return curve;
}

nlohmann::json FewShotToJson(const FewShotCurve& curve) {
  nlohmann::json points = nlohmann::json::array();
  for (const FewShotPoint& p : curve.points) {
    nlohmann::json families = nlohmann::json::object();
    for (const auto& [family, f] : p.family) {
      families[family] = {{"episodes", f.episodes}, {"sr", f.sr}, {"strict_success_pct", f.strict_success_pct}};
    }
    points.push_back({{"demonstrations", p.demonstrations},
                      {"dir", p.dir},
                      {"grounder", p.grounder},
                      {"families", families},
                      {"macro",
                       {{"episodes", p.macro.episodes},
                        {"sr", p.macro.sr},
                        {"strict_success_pct", p.macro.strict_success_pct}}}});
  }
  return {{"config", curve.config},
          {"families", curve.families},
          {"definitions",
           {{"sr", "the paper's SR: 100 x mean partial-credit reward over every episode"},
            {"strict_success_pct", "percent of episodes with reward >= 0.99"},
            {"macro", "mean of the per-family figures"}}},
          {"points", points}};
}

std::string FewShotMarkdown(const FewShotCurve& curve) {
  std::string out = absl::StrCat("# Few-shot: SR against demonstrations per family (", curve.config, ")\n\n",
                                 "SR = mean partial-credit reward x 100 (the paper's); strict = percent of "
                                 "episodes at reward >= 0.99.\n\n| demonstrations | grounder | run |");
  for (const std::string& family : curve.families) absl::StrAppend(&out, " ", FamilyLabel(family), " SR / strict |");
  absl::StrAppend(&out, " macro SR / strict | episodes |\n|---:|---|---|");
  for (size_t i = 0; i <= curve.families.size(); ++i) absl::StrAppend(&out, "---:|");
  absl::StrAppend(&out, "---:|\n");
  for (const FewShotPoint& p : curve.points) {
    absl::StrAppend(&out, "| ", p.demonstrations, " | ", p.grounder.empty() ? "-" : p.grounder, " | `", p.dir,
                    "` |");
    for (const std::string& family : curve.families) {
      auto it = p.family.find(family);
      if (it == p.family.end()) {
        absl::StrAppend(&out, " - |");
      } else {
        absl::StrAppend(&out, absl::StrFormat(" %.2f / %.1f |", it->second.sr, it->second.strict_success_pct));
      }
    }
    absl::StrAppend(&out, absl::StrFormat(" %.2f / %.1f | %d |\n", p.macro.sr, p.macro.strict_success_pct,
                                          p.macro.episodes));
  }
  absl::StrAppend(&out, "\nFor scale, the paper's ExS2D macro SR is ", absl::StrFormat("%.2f", kPaperExs2dSuccessRate),
                  " (its simulated demonstration counts are not in our reference notes). ", kPaperComparisonNote,
                  "\n");
  return out;
}

absl::StatusOr<cv::Mat> DrawFewShotChart(const FewShotCurve& curve) {
  if (curve.points.empty()) return absl::InvalidArgumentError("few-shot chart: no point");
  try {
    cv::Mat image(kHeight, kWidth, CV_8UC3, kWhite);
    const int plot_w = kWidth - kLeft - kRight;
    const int plot_h = kHeight - kTop - kBottom;
    const int base_y = kTop + plot_h;
    const double lo = std::log10(static_cast<double>(curve.points.front().demonstrations));
    double hi = std::log10(static_cast<double>(curve.points.back().demonstrations));
    const double span = hi - lo > 1e-9 ? hi - lo : 1.0;
    auto x_of = [&](int demos) {
      const double t = curve.points.size() == 1 ? 0.5 : (std::log10(static_cast<double>(demos)) - lo) / span;
      return kLeft + 20 + static_cast<int>(std::lround(t * (plot_w - 40)));
    };
    auto y_of = [&](double sr) { return base_y - static_cast<int>(std::lround(std::clamp(sr, 0.0, 100.0) / 100.0 * plot_h)); };
    Text(image, absl::StrCat("SR against demonstrations per family (", curve.config, ")"), {kLeft, 30}, 0.65,
         kBlack, 2);
    for (int v = 0; v <= 100; v += 10) {
      const int y = y_of(v);
      cv::line(image, {kLeft, y}, {kLeft + plot_w, y}, kGrid, 1);
      const std::string label = absl::StrCat(v);
      Text(image, label, {kLeft - 10 - TextWidth(label, 0.45), y + 5}, 0.45, kText);
    }
    cv::line(image, {kLeft, kTop}, {kLeft, base_y}, kBlack, 1);
    cv::line(image, {kLeft, base_y}, {kLeft + plot_w, base_y}, kBlack, 1);
    Text(image, "SR (mean reward x 100)", {8, kTop - 12}, 0.45, kText);
    for (const FewShotPoint& p : curve.points) {
      const int x = x_of(p.demonstrations);
      cv::line(image, {x, base_y}, {x, base_y + 5}, kBlack, 1);
      const std::string label = absl::StrCat(p.demonstrations);
      Text(image, label, {x - TextWidth(label, 0.45) / 2, base_y + 22}, 0.45, kBlack);
    }
    const std::string x_label = "demonstrations per family (log scale)";
    Text(image, x_label, {kLeft + (plot_w - TextWidth(x_label, 0.5)) / 2, base_y + 50}, 0.5, kBlack);

    int legend_y = kTop + 10;
    auto series = [&](const std::string& label, const cv::Scalar& color, int thickness, auto value_of) {
      cv::Point previous(-1, -1);
      for (const FewShotPoint& p : curve.points) {
        double value;
        if (!value_of(p, &value)) {
          previous = {-1, -1};
          continue;
        }
        const cv::Point here(x_of(p.demonstrations), y_of(value));
        if (previous.x >= 0) cv::line(image, previous, here, color, thickness, cv::LINE_AA);
        cv::circle(image, here, thickness + 3, color, cv::FILLED, cv::LINE_AA);
        previous = here;
      }
      cv::line(image, {kLeft + plot_w + 16, legend_y - 5}, {kLeft + plot_w + 40, legend_y - 5}, color, thickness,
               cv::LINE_AA);
      Text(image, label, {kLeft + plot_w + 46, legend_y}, 0.42, kBlack);
      legend_y += 24;
    };
    for (size_t i = 0; i < curve.families.size(); ++i) {
      const std::string& family = curve.families[i];
      series(FamilyLabel(family), FamilyColor(i), 2, [&](const FewShotPoint& p, double* value) {
        auto it = p.family.find(family);
        if (it == p.family.end()) return false;
        *value = it->second.sr;
        return true;
      });
    }
    series("macro-average", kBlack, 3, [](const FewShotPoint& p, double* value) {
      *value = p.macro.sr;
      return p.macro.episodes > 0;
    });
    return image;
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("few-shot chart: OpenCV: ", e.what()));
  }
}

absl::Status WriteFewShotChart(const FewShotCurve& curve, const std::string& path) {
  absl::StatusOr<cv::Mat> image = DrawFewShotChart(curve);
  if (!image.ok()) return image.status();
  try {
    if (!cv::imwrite(path, *image)) return absl::InternalError(absl::StrCat("few-shot chart: cannot write ", path));
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("few-shot chart: writing ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::bench
