#include "services/grounding/backends/learned/learned_grounder.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/learned/network_input.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding::learned {
namespace {

using domain::ObjectCategory;

// Records the wall time since the previous lap under a stage name, when profiling (timings not null).
class StageClock {
 public:
  StageClock(StageTimings* timings, absl::string_view prefix)
      : timings_(timings), prefix_(prefix), last_(std::chrono::steady_clock::now()) {}
  void Lap(absl::string_view stage) {
    if (timings_ == nullptr) return;
    const auto now = std::chrono::steady_clock::now();
    timings_->Add(absl::StrCat(prefix_, stage),
                  std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  StageTimings* timings_;
  std::string prefix_;
  std::chrono::steady_clock::time_point last_;
};

struct Argmax {
  int row = -1;
  int col = -1;
  double probability = 0.0;
  cv::Mat map;  // CV_32F probabilities, rows x cols.
};

// Softmax over the allowed cells of logits [H, W] (the first rows x cols cells are the real grid).
absl::StatusOr<Argmax> MaskedArgmax(const torch::Tensor& logits, const torch::Tensor& allowed, int rows, int cols,
                                    absl::string_view stream) {
  torch::Tensor grid_logits = logits.narrow(0, 0, rows).narrow(1, 0, cols);
  torch::Tensor grid_allowed = allowed.narrow(0, 0, rows).narrow(1, 0, cols);
  if (!grid_allowed.any().item<bool>()) {
    return absl::NotFoundError(absl::StrCat("the ", stream, " mask covers no cell of the workspace"));
  }
  torch::Tensor masked = grid_logits.masked_fill(grid_allowed.logical_not(), -std::numeric_limits<float>::infinity());
  torch::Tensor probabilities = torch::softmax(masked.reshape({-1}), 0).reshape({rows, cols}).contiguous();
  const int64_t index = probabilities.reshape({-1}).argmax().item<int64_t>();
  Argmax result;
  result.row = static_cast<int>(index / cols);
  result.col = static_cast<int>(index % cols);
  result.probability = probabilities.reshape({-1})[index].item<double>();
  result.map = cv::Mat(rows, cols, CV_32F, probabilities.data_ptr<float>()).clone();
  return result;
}

// Height of the surface the object will rest on around `p`: the median over a disk, ignoring the picked
// object's own cells (it leaves) and unseen cells.
float SurfaceHeight(const Heightmap& map, const cv::Mat& exclude, cv::Point p, int radius) {
  std::vector<float> values;
  for (int r = std::max(0, p.y - radius); r <= std::min(map.height.rows - 1, p.y + radius); ++r) {
    for (int c = std::max(0, p.x - radius); c <= std::min(map.height.cols - 1, p.x + radius); ++c) {
      if ((r - p.y) * (r - p.y) + (c - p.x) * (c - p.x) > radius * radius) continue;
      if (!map.valid.at<uint8_t>(r, c) || (!exclude.empty() && exclude.at<uint8_t>(r, c))) continue;
      values.push_back(map.height.at<float>(r, c));
    }
  }
  if (values.empty()) return 0.0f;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

bool Pickable(ObjectCategory category) {
  return category == ObjectCategory::kBlock || category == ObjectCategory::kLetter ||
         category == ObjectCategory::kKitPiece;
}

double ObjectHeight(const ParsedObject& o) { return o.object.size_z_m > 0.0 ? o.object.size_z_m : o.object.top_height_m; }

cv::Point Cell(const cv::Point2d& px) { return {static_cast<int>(std::floor(px.x)), static_cast<int>(std::floor(px.y))}; }

}  // namespace

namespace {

constexpr int kMaxShiftPx = 4;  // ±12.5 mm: the FCN's 6.25 mm cell and a little more.
constexpr double kRegionAreaRatio = 2.0;

// `v` (pixels, x = columns, y = rows: the world's x and y) turned by `angle` about world z, as a held object
// turns when place yaw exceeds pick yaw.
cv::Point2d Turned(cv::Point2d v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

// The turned object mask of a rotation crop, carried with the pick, laid on the target mask around a place
// pixel: the sums every shift of that place needs. Crop pixel (i, j) around a centre at continuous pixel c
// shows grid pixel floor(c + 1 + i - C / 2) (network_input.cc's sampling grid at a pixel centre).
class CropOnTarget {
 public:
  CropOnTarget(const float* object, int crop_px, const float* target, int height, int width,
               cv::Point2d place_px)
      : o_(object),
        crop_px_(crop_px),
        t_(target),
        height_(height),
        width_(width),
        row0_(static_cast<int>(std::floor(place_px.y + 1.0 - crop_px / 2.0))),
        col0_(static_cast<int>(std::floor(place_px.x + 1.0 - crop_px / 2.0))) {
    // The object's bounding box in the crop: cells outside it add exact zeros to every sum.
    for (int i = 0; i < crop_px; ++i) {
      for (int j = 0; j < crop_px; ++j) {
        const float v = o_[i * crop_px + j];
        area_ += v;
        if (v != 0.0f)
          i_lo_ = std::min(i_lo_, i), i_hi_ = std::max(i_hi_, i), j_lo_ = std::min(j_lo_, j),
          j_hi_ = std::max(j_hi_, j);
      }
    }
  }
  double area() const { return area_; }
  void set_target(const float* target) { t_ = target; }
  // Σ object · target with the place shifted by (dr, dc) pixels.
  double Intersection(int dr, int dc) const {
    double intersection = 0.0;
    for (int i = i_lo_; i <= i_hi_; ++i) {
      const int r = row0_ + dr + i;
      if (r < 0 || r >= height_) continue;
      for (int j = j_lo_; j <= j_hi_; ++j) {
        const int c = col0_ + dc + j;
        if (c < 0 || c >= width_) continue;
        intersection += t_[r * width_ + c] * o_[i * crop_px_ + j];
      }
    }
    return intersection;
  }

 private:
  const float* o_;
  int crop_px_;
  const float* t_;
  int height_, width_;
  int row0_, col0_;
  double area_ = 0.0;
  int i_lo_ = 1 << 30, i_hi_ = -1, j_lo_ = 1 << 30, j_hi_ = -1;
};

// The best of score(dr, dc) over the place shifts on the square rings around (0, 0), ring by ring out to
// max_radius: a shift replaces the best only when it beats it by more than 1e-6, so ties keep the smaller
// ring and, on a ring, the first shift in row order. stop(radius, best) before each ring > 0 ends the search.
struct RingBest {
  double score;
  int dr, dc;
};
template <typename Score, typename Stop>
RingBest BestOnRings(int max_radius, const Score& score, const Stop& stop) {
  RingBest best{score(0, 0), 0, 0};
  for (int radius = 1; radius <= max_radius; ++radius) {
    if (stop(radius, best.score)) break;
    for (int dr = -radius; dr <= radius; ++dr) {
      for (int dc = -radius; dc <= radius; ++dc) {
        if (std::max(std::abs(dr), std::abs(dc)) != radius) continue;
        const double v = score(dr, dc);
        if (v > best.score + 1e-6) best = {v, dr, dc};
      }
    }
  }
  return best;
}

}  // namespace

// The place refinement at full resolution (the FCN decides on 6.25 mm cells, the kit's tolerance is 1 cm):
// the shift of the place pixel, within ±kMaxShiftPx on each axis, at which the largest share of the
// object's detection mask, turned as decided and carried with the pick pixel, lies on the target's mask
// (coverage, not IoU: the target's part inside a window moves with the window, and IoU would pull an
// object towards the edge of a large target). Ties keep the smaller shift and a gain under kMinGain keeps
// the network's place, so an object inside a large target (a block in a bowl, a letter in a zone) stays
// where the network put it, and one that sticks out is pulled in.
//
// A *region* target (its mask at least kRegionAreaRatio times the object's: a zone, a bowl; not a kit hole
// or a block to stack on, which the object matches in size) must hold the whole object. There the place
// stream's masked argmax often lies on the region's very edge (its favourite cell is outside the mask, and
// the nearest allowed cell is a border cell: the letters that ended 34-99 % inside their zone), further out
// than ±kMaxShiftPx can pull back. So for a region target whose coverage stays below kFullCoverage within
// ±kMaxShiftPx the search goes on ring by ring up to ±kMaxRegionShiftPx and stops at the first ring that
// reaches full coverage; and a shift that reaches full coverage is taken even when it gains under
// kMinGain (98 % inside is a miss for "in the zone"). For a region the coverage is measured on its mask less
// a kRegionMarginPx border, so that "full" keeps the object's outline ~6 mm inside the detected edge.
// object_mask [C, C] (ObjectCrops' mask channel, turned), target_mask [H, W] (the stack's channel 5).
cv::Point2d OverlapShift(const torch::Tensor& object_mask, const torch::Tensor& target_mask,
                         cv::Point2d place_px, int crop_px) {
  constexpr int kMaxRegionShiftPx = 16;  // 5 cm at 3.125 mm/px: a 15 cm zone's corner to well inside.
  constexpr double kMinGain = 0.02;
  constexpr double kFullCoverage = 0.999;
  constexpr int kRegionMarginPx = 2;
  const torch::Tensor object = object_mask.contiguous();
  const torch::Tensor target = target_mask.contiguous();
  const int height = static_cast<int>(target.size(0)), width = static_cast<int>(target.size(1));
  CropOnTarget laid(object.data_ptr<float>(), crop_px, target.data_ptr<float>(), height, width, place_px);
  const double object_area = laid.area();
  if (object_area < 1.0) return {0.0, 0.0};
  auto coverage = [&](int dr, int dc) { return laid.Intersection(dr, dc) / object_area; };
  const bool region = target.sum().item<double>() >= kRegionAreaRatio * object_area;
  cv::Mat inner;  // A region's mask less a kRegionMarginPx border: its edge pixels are half zone, half table.
  if (region) {
    const cv::Mat full(height, width, CV_32F, target.data_ptr<float>());
    cv::erode(full, inner,
              cv::getStructuringElement(cv::MORPH_RECT, {2 * kRegionMarginPx + 1, 2 * kRegionMarginPx + 1}));
    laid.set_target(inner.ptr<float>());
  }
  const double unshifted = coverage(0, 0);
  if (region && unshifted >= kFullCoverage) return {0.0, 0.0};
  const RingBest best =
      BestOnRings(region ? kMaxRegionShiftPx : kMaxShiftPx, coverage,
                  [](int radius, double v) { return radius > kMaxShiftPx && v >= kFullCoverage; });
  if (best.score < unshifted + kMinGain && !(region && best.score >= kFullCoverage)) return {0.0, 0.0};
  return {static_cast<double>(best.dc), static_cast<double>(best.dr)};
}

// A target of the object's own size (a kit hole, a block to stack on) fixes the turn as well as the
// place, and the masks say which turn best: the turn's best IoU over the place shifts within
// ±kMaxShiftPx. Why not the network's turn: its mask-overlap logit is the IoU at the unshifted place, which
// the FCN chose on a 6.25 mm cell, and a few millimetres off the place a wrong turn of a nearly symmetric
// piece (the triangle at ±120°, the E at 180°) can overlap as well as the right one; the learned logits
// then pick the wrong one, and the rigid carry swings the piece's origin off the hole (a piece's origin is
// not its mask's centroid: 6.7 mm apart for the triangle). Turns within kTurnIouMargin of the best IoU are
// the masks' ties (a square's quarter turns, an X's): among them the network's most probable.
TurnMatch MatchTurn(const torch::Tensor& object_masks, const torch::Tensor& target_mask, cv::Point2d place_px,
                    int crop_px, const torch::Tensor& rotation_probabilities, cv::Point2d pick_shift_px) {
  constexpr double kTurnIouMargin = 0.01;
  const torch::Tensor objects = object_masks.contiguous();
  const torch::Tensor target = target_mask.contiguous();
  const torch::Tensor probabilities = rotation_probabilities.to(torch::kDouble).contiguous();
  const int rotations = static_cast<int>(objects.size(0));
  const int height = static_cast<int>(target.size(0)), width = static_cast<int>(target.size(1));
  const double target_area = target.sum().item<double>();
  TurnMatch match;
  std::vector<double> iou(rotations, -1.0);
  std::vector<cv::Point2d> shift(rotations);  // From place_px: the pick's move turned, then the ring shift.
  double best_iou = -1.0;
  for (int k = 0; k < rotations; ++k) {
    const cv::Point2d moved = Turned(pick_shift_px, 2.0 * M_PI * k / rotations);
    CropOnTarget laid(objects[k].data_ptr<float>(), crop_px, target.data_ptr<float>(), height, width,
                      place_px + moved);
    if (laid.area() < 1.0) return match;
    if (k == 0 && target_area >= kRegionAreaRatio * laid.area()) return match;  // A region: any turn fits.
    const RingBest best = BestOnRings(
        kMaxShiftPx,
        [&](int dr, int dc) {
          const double intersection = laid.Intersection(dr, dc);
          return intersection / std::max(1.0, laid.area() + target_area - intersection);
        },
        [](int, double) { return false; });
    iou[k] = best.score;
    shift[k] = moved + cv::Point2d(best.dc, best.dr);
    best_iou = std::max(best_iou, iou[k]);
  }
  if (best_iou <= 0.0) return match;
  const double* p = probabilities.data_ptr<double>();
  for (int k = 0; k < rotations; ++k) {
    if (iou[k] < best_iou - kTurnIouMargin) continue;
    if (match.bin < 0 || p[k] > p[match.bin]) match.bin = k;
  }
  match.shift = shift[match.bin];
  match.iou = iou[match.bin];
  return match;
}

// The pick stream decides on 6.25 mm half-resolution cells, and a cell counts as the object's when any of
// its four pixels is: so a pick can land beside the object (a cell straddling its edge) or in a hole of it
// (the U's opening, where the piece's origin lies but no part of it does), and suction there grips nothing.
// The decided cell is kept when its full-resolution pixel is inside the mask with its eight neighbours (the
// suction cup's centre on the object, not on its edge); otherwise the pick moves to the nearest such
// interior pixel within kMaxPickSnapPx, or, when the mask has none there (a stroke two pixels wide), to the
// nearest mask pixel. The place follows: the tool's place moves by the pick's move turned with the object,
// and MatchTurn and OverlapShift then lay the object crop cut around this pick on the target.
cv::Point2d PickOnMask(const torch::Tensor& pick_mask, cv::Point2d pick_px) {
  constexpr int kMaxPickSnapPx = kMaxShiftPx;
  const torch::Tensor mask = pick_mask.contiguous();
  const int height = static_cast<int>(mask.size(0)), width = static_cast<int>(mask.size(1));
  const float* m = mask.data_ptr<float>();
  const auto on = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < height && c < width && m[r * width + c] > 0.5f;
  };
  const auto interior = [&](int r, int c) {
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (!on(r + dr, c + dc)) return false;
      }
    }
    return true;
  };
  const cv::Point cell = Cell(pick_px);
  const int r0 = cell.y, c0 = cell.x;
  if (interior(r0, c0)) return pick_px;
  double best_interior = std::numeric_limits<double>::infinity(), best_on = best_interior;
  cv::Point2d to_interior = pick_px, to_on = pick_px;
  for (int r = r0 - kMaxPickSnapPx; r <= r0 + kMaxPickSnapPx; ++r) {
    for (int c = c0 - kMaxPickSnapPx; c <= c0 + kMaxPickSnapPx; ++c) {
      if (!on(r, c)) continue;
      const double d = std::hypot(c - pick_px.x, r - pick_px.y);
      if (d < best_on) best_on = d, to_on = cv::Point2d(c, r);
      if (d < best_interior && interior(r, c)) best_interior = d, to_interior = cv::Point2d(c, r);
    }
  }
  return std::isfinite(best_interior) ? to_interior : to_on;
}

namespace {

// glibc hands every block above its mmap threshold back to the kernel on free. The threshold starts at
// 128 KiB and only rises when a larger mmapped block is freed, so whether the network's activations (0.5 to
// 2.6 MB, dozens per GroundSubtask) page-fault afresh on every call depended on what the process happened to
// free before: in the profile a GroundSubtask took twice the CPU time when nothing large had been freed
// (bench/learned_profile_bench.cc, services/grounding/backends/learned/README.md). Fixed thresholds keep
// them in the heap and reused: blocks up to 32 MiB come from the heap, and up to 64 MiB of free heap top is
// kept. Process-wide, set once.
void KeepActivationsInTheHeap() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
  });
}

// libtorch reports misuse by throwing c10::Error (a tensor that does not fit a layer, `.view` on a
// non-contiguous tensor, an index out of range), OpenCV by cv::Exception; the Grounder interface carries
// absl::Status only. INTERNAL: such a throw is this backend's fault (or its model's), never the request's.
absl::Status ThrownAt(absl::string_view stage, const std::exception& error, bool from_torch) {
  const std::string what = error.what();
  return absl::InternalError(
      absl::StrCat("learned backend, stage ", stage, ": ",
                   from_torch ? "libtorch error: " : "exception: ", what.substr(0, what.find('\n'))));
}

// Runs `body` (which returns a StatusOr or Status) and turns anything it throws into ThrownAt(*stage):
// `body` keeps *stage naming the stage in progress.
template <typename Body>
auto Guarded(const std::string& prefix, const std::string* stage, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const c10::Error& error) {
    return ThrownAt(absl::StrCat(prefix, *stage), error, true);
  } catch (const std::exception& error) {
    return ThrownAt(absl::StrCat(prefix, *stage), error, false);
  }
}

}  // namespace

absl::StatusOr<LearnedDecision> DecideWithNetwork(GroundingNetwork& network, const Heightmap& heightmap,
                                                  const cv::Mat& pick_mask, const cv::Mat& target_mask,
                                                  const std::vector<int64_t>& tokens, bool restrict_to_masks,
                                                  bool detection_masks, StageTimings* timings,
                                                  absl::string_view stage_prefix,
                                                  const LearnedDecision* known_pick) {
  const std::string stage = "input_stack";
  return Guarded(std::string(stage_prefix), &stage, [&]() -> absl::StatusOr<LearnedDecision> {
    StageClock clock(timings, stage_prefix);
    ASSIGN_OR_RETURN(SceneStack stack, MakeSceneStack(heightmap, pick_mask, target_mask));
    clock.Lap("input_stack");
    return DecideOnStack(network, stack.full, stack.rows, stack.cols, tokens, restrict_to_masks,
                         detection_masks, timings, stage_prefix, known_pick);
  });
}

absl::StatusOr<LearnedDecision> DecideOnStack(GroundingNetwork& network, const torch::Tensor& stack, int rows,
                                              int cols, const std::vector<int64_t>& tokens,
                                              bool restrict_to_masks, bool detection_masks,
                                              StageTimings* timings, absl::string_view stage_prefix,
                                              const LearnedDecision* known_pick) {
  std::string stage = "embed";  // The stage in progress, named in an error (the profile's stage names).
  return Guarded(std::string(stage_prefix), &stage, [&]() -> absl::StatusOr<LearnedDecision> {
    StageClock clock(timings, stage_prefix);
    // Inference mode: no autograd records or version counters (the decision leaves as cv::Mats).
    c10::InferenceMode inference;
    const NetworkShape& shape = network->shape();
    torch::Tensor full = stack.unsqueeze(0);
    torch::Tensor token_ids = torch::tensor(tokens, torch::kLong).unsqueeze(0);
    torch::Tensor embedding = network->Embed(token_ids);
    clock.Lap("embed");
    stage = "half_masks";
    const int half_rows = (rows + 1) / 2, half_cols = (cols + 1) / 2;
    torch::Tensor half_masks = torch::avg_pool2d(full.narrow(1, 4, 2), 2)[0] > 0;  // [2, H/2, W/2]
    torch::Tensor everywhere = torch::ones_like(half_masks[0]);
    clock.Lap("half_masks");

    Argmax pick;
    if (known_pick != nullptr) {
      // The pick stream reads the scene and the object's mask only (PickInput), so a pass that changes the
      // target mask alone would choose the same pick: keep the known one.
      pick.row = known_pick->pick_half_cell.y;
      pick.col = known_pick->pick_half_cell.x;
      pick.probability = known_pick->pick_probability;
      pick.map = known_pick->pick_map;
    } else {
      stage = "pick_forward";
      torch::Tensor pick_logits = network->pick->forward(PickInput(full), embedding)[0][0];
      clock.Lap("pick_forward");
      stage = "pick_argmax";
      ASSIGN_OR_RETURN(pick, MaskedArgmax(pick_logits, restrict_to_masks ? half_masks[0] : everywhere,
                                          half_rows, half_cols, "pick"));
      clock.Lap("pick_argmax");
    }
    stage = "place_forward";
    torch::Tensor pick_half =
        torch::tensor({static_cast<float>(pick.row), static_cast<float>(pick.col)}).view({1, 2});
    torch::Tensor place_logits = network->place->forward(PlaceInput(full, pick_half), embedding)[0][0];
    clock.Lap("place_forward");
    stage = "place_argmax";
    ASSIGN_OR_RETURN(Argmax place, MaskedArgmax(place_logits, restrict_to_masks ? half_masks[1] : everywhere,
                                                half_rows, half_cols, "place"));
    clock.Lap("place_argmax");

    LearnedDecision decision;
    decision.pick_half_cell = cv::Point(pick.col, pick.row);
    // A half-resolution cell (r, c) covers full-resolution pixels 2r, 2r + 1: its centre is at 2r + 0.5.
    const cv::Point2d pick_cell_centre(2.0 * pick.col + 0.5, 2.0 * pick.row + 0.5);
    if (known_pick != nullptr) {
      decision.pick_px = known_pick->pick_px;
    } else {
      decision.pick_px = detection_masks ? PickOnMask(stack[4], pick_cell_centre) : pick_cell_centre;
    }
    decision.place_px = cv::Point2d(2.0 * place.col + 0.5, 2.0 * place.row + 0.5);
    stage = "rotation_crops";
    torch::Tensor pick_full =
        torch::tensor({static_cast<float>(decision.pick_px.y), static_cast<float>(decision.pick_px.x)})
            .view({1, 2});
    torch::Tensor place_full =
        torch::tensor({static_cast<float>(decision.place_px.y), static_cast<float>(decision.place_px.x)})
            .view({1, 2});
    torch::Tensor object_crops = ObjectCrops(full, pick_full, shape.crop_px, shape.rotations);
    torch::Tensor target_crops = TargetCrops(full, place_full, shape.crop_px);
    clock.Lap("rotation_crops");
    stage = "rotation_forward";
    torch::Tensor rotation_logits =
        network->rotation->forward(object_crops, target_crops, embedding, shape.rotations,
                                   torch::full({1}, detection_masks ? 1.0f : 0.0f))[0];
    clock.Lap("rotation_forward");
    stage = "rotation_argmax";
    torch::Tensor rotation_probabilities = torch::softmax(rotation_logits, 0);
    decision.rotation_bin = static_cast<int>(rotation_probabilities.argmax().item<int64_t>());
    decision.rotation_probability = rotation_probabilities[decision.rotation_bin].item<double>();
    clock.Lap("rotation_argmax");
    if (detection_masks && shape.rotation_guidance) {
      stage = "place_shift";
      // The place stream placed the tool for the decided cell's centre; a pick moved onto the mask by d moves
      // the tool's place by d turned with the object (PickOnMask).
      const cv::Point2d pick_shift = decision.pick_px - pick_cell_centre;
      const TurnMatch match = MatchTurn(object_crops.select(1, kCropChannels - 1), stack[5],
                                        decision.place_px, shape.crop_px, rotation_probabilities, pick_shift);
      if (match.bin >= 0) {
        decision.rotation_bin = match.bin;
        decision.rotation_probability = rotation_probabilities[match.bin].item<double>();
        decision.place_px += match.shift;
      } else {
        decision.place_px += Turned(pick_shift, 2.0 * M_PI * decision.rotation_bin / shape.rotations);
        decision.place_px += OverlapShift(object_crops[decision.rotation_bin][kCropChannels - 1], stack[5],
                                          decision.place_px, shape.crop_px);
      }
      clock.Lap("place_shift");
    }
    decision.pick_probability = pick.probability;
    decision.place_probability = place.probability;
    decision.pick_map = pick.map;
    decision.place_map = place.map;
    return decision;
  });
}

absl::StatusOr<std::unique_ptr<LearnedGrounder>> LearnedGrounder::Create(const LearnedConfig& config) {
  if (config.threads < 1 || config.threads > 64) {
    return absl::InvalidArgumentError(absl::StrCat("learned.threads must be in 1..64, got ", config.threads));
  }
  if (!(config.fixed_mask_size_m > 0.0 && config.fixed_mask_size_m < 1.0)) {
    return absl::InvalidArgumentError("learned.fixed_mask_size_m must be in (0, 1) m");
  }
  if (!(config.refine_crop_size_m > 0.0 && config.refine_crop_size_m < 1.0)) {
    return absl::InvalidArgumentError("learned.refine_crop_size_m must be in (0, 1) m");
  }
  const std::string stage = "start-up";
  return Guarded("", &stage, [&]() -> absl::StatusOr<std::unique_ptr<LearnedGrounder>> {
    ASSIGN_OR_RETURN(LoadedModel model, LoadModel(config.model_path));
    ASSIGN_OR_RETURN(std::unique_ptr<ClassicalGrounder> detection,
                     ClassicalGrounder::Create(config.detection));
    torch::set_num_threads(config.threads);
    KeepActivationsInTheHeap();
    return std::unique_ptr<LearnedGrounder>(
        new LearnedGrounder(config, std::move(detection), std::move(model)));
  });
}

absl::StatusOr<SceneResult> LearnedGrounder::DescribeScene(const Observation& observation,
                                                           const WorkspaceBounds& workspace,
                                                           absl::Time deadline) const {
  return detection_->DescribeScene(observation, workspace, deadline);
}

absl::StatusOr<std::vector<Detection>> LearnedGrounder::Detect(const Observation& observation,
                                                               const WorkspaceBounds& workspace,
                                                               const std::vector<std::string>& queries,
                                                               absl::Time deadline) const {
  return detection_->Detect(observation, workspace, queries, deadline);
}

absl::StatusOr<SegmentResult> LearnedGrounder::Segment(const Observation& observation,
                                                       const WorkspaceBounds& workspace, const cv::Rect& box_px,
                                                       absl::Time deadline) const {
  return detection_->Segment(observation, workspace, box_px, deadline);
}

absl::StatusOr<LearnedDecision> LearnedGrounder::Decide(const Heightmap& heightmap, const cv::Mat& pick_mask,
                                                        const cv::Mat& target_mask,
                                                        const std::vector<int64_t>& tokens,
                                                        bool restrict_to_masks, bool detection_masks,
                                                        StageTimings* timings) const {
  GroundingNetwork network = model_.network;  // Shares the module; forward passes write no state.
  return DecideWithNetwork(network, heightmap, pick_mask, target_mask, tokens, restrict_to_masks,
                           detection_masks, timings);
}

absl::StatusOr<GroundingResult> LearnedGrounder::GroundSubtask(const GroundSubtaskRequest& request) const {
  return GroundSubtaskTimed(request, nullptr);
}

absl::StatusOr<GroundingResult> LearnedGrounder::GroundSubtaskTimed(const GroundSubtaskRequest& request,
                                                                    StageTimings* timings) const {
  std::string stage = "request";
  return Guarded("", &stage, [&] { return GroundSubtaskStages(request, timings, stage); });
}

absl::StatusOr<GroundingResult> LearnedGrounder::GroundSubtaskStages(const GroundSubtaskRequest& request,
                                                                     StageTimings* timings,
                                                                     std::string& stage) const {
  StageClock clock(timings, "");
  RETURN_IF_ERROR(ValidateGroundSubtaskRequest(request));
  RETURN_IF_ERROR(RequireSuctionTool(request.end_effector,
                                     "the learned backend's model was trained on suction demonstrations and "
                                     "picks a suction point"));
  stage = "detection";
  // 1. Detection: the subtask's object and target, their masks and ids.
  GroundSubtaskRequest detection_request = request;
  detection_request.mask_mode = MaskMode::kAdaptive;
  detection_request.refine = false;
  detection_request.want_affordance_maps = false;
  ASSIGN_OR_RETURN(GroundingResult detected, detection_->GroundSubtask(detection_request));
  clock.Lap("detection");
  stage = "parse_scene";
  ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> parsed,
                   detection_->ParseScene(request.observation, request.workspace));
  clock.Lap("parse_scene");
  const Heightmap& heightmap = parsed->heightmap;
  const HeightmapGeometry& geometry = heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  RETURN_IF_ERROR(CheckDeadline(request.deadline, "learned streams"));

  // 2. Masks by mode.
  stage = "masks_and_tokens";
  cv::Mat pick_mask, target_mask;
  switch (request.mask_mode) {
    case MaskMode::kAdaptive:
      pick_mask = detected.pick_mask;
      target_mask = detected.place_mask;
      break;
    case MaskMode::kFixed:
      pick_mask = FixedSquareAround(detected.pick_mask, config_.fixed_mask_size_m, pixel);
      target_mask = FixedSquareAround(detected.place_mask, config_.fixed_mask_size_m, pixel);
      break;
    case MaskMode::kNone:
      break;
  }
  const bool restrict_to_masks = request.mask_mode != MaskMode::kNone;
  const bool detection_masks = request.mask_mode == MaskMode::kAdaptive;

  // 3. The three streams.
  domain::Subtask subtask = request.subtask;
  const std::vector<std::string> colors = detection_->parser().ColorNames();
  const std::vector<std::string> labels = detection_->parser().matcher().Labels();
  subtask.pick = CompleteObjectRef(subtask.pick, colors, labels);
  subtask.target = CompleteObjectRef(subtask.target, colors, labels);
  // With masks the detection stage has read every word (it found the objects); without them the network
  // must understand each one itself, which a model trained with token dropout can do with the words it
  // knows (it was shown subtasks missing a colour, label or location); any other model refuses.
  std::vector<std::string> untaught;
  const bool knows_missing_words =
      model_.training.is_object() && model_.training.value("token_dropout", 0.0) > 0.0;
  ASSIGN_OR_RETURN(std::vector<int64_t> tokens, restrict_to_masks || knows_missing_words
                                                    ? model_.vocabulary.EncodeForMasks(subtask, untaught)
                                                    : model_.vocabulary.Encode(subtask));
  clock.Lap("masks_and_tokens");
  ASSIGN_OR_RETURN(LearnedDecision decision, Decide(heightmap, pick_mask, target_mask, tokens,
                                                    restrict_to_masks, detection_masks, timings));
  clock = StageClock(timings, "");

  // 4. Refinement: segment what lies under the first place estimate again and re-run on it.
  bool refined = false;
  if (request.mask_mode == MaskMode::kAdaptive && request.refine) {
    RETURN_IF_ERROR(CheckDeadline(request.deadline, "refinement"));
    stage = "refine_segment";
    const int half = std::max(1, static_cast<int>(std::lround(0.5 * config_.refine_crop_size_m / pixel)));
    const cv::Rect box = SquareAround(Cell(decision.place_px), half, geometry.size());
    absl::StatusOr<SegmentResult> segment = detection_->Segment(request.observation, request.workspace, box, request.deadline);
    clock.Lap("refine_segment");
    if (segment.ok() && !segment->mask.empty() && segment->object_id != detected.pick_object_id &&
        segment->object_id == detected.place_object_id && MaskIou(segment->mask, target_mask) < 0.9) {
      target_mask = segment->mask;
      // Only the target mask changed: the place and rotation streams run again, the pick is kept.
      GroundingNetwork network = model_.network;
      ASSIGN_OR_RETURN(
          decision, DecideWithNetwork(network, heightmap, pick_mask, target_mask, tokens, restrict_to_masks,
                                      detection_masks, timings, "refine/", &decision));
      clock = StageClock(timings, "");
      refined = true;
    }
  }

  // 5. Identity, heights and sizes from the scene object under the learned pick.
  stage = "conversions";
  const cv::Point pick_cell = Cell(decision.pick_px);
  const cv::Point place_cell = Cell(decision.place_px);
  const ParsedObject* picked = nullptr;
  for (const ParsedObject& object : parsed->objects) {
    if (!Pickable(object.object.category) || !geometry.Contains(pick_cell)) continue;
    if (object.mask.at<uint8_t>(pick_cell)) {
      if (picked == nullptr || object.object.top_height_m > picked->object.top_height_m) picked = &object;
    }
  }
  const Eigen::Vector3d pick_world = geometry.PixelCenterToWorld(decision.pick_px.y, decision.pick_px.x, 0.0);
  if (picked == nullptr) {
    return absl::NotFoundError(absl::StrFormat("subtask \"%s\": the learned pick at (%.3f, %.3f) m lies on no object",
                                               request.subtask.id, pick_world.x(), pick_world.y()));
  }
  const ParsedObject* placed_on = nullptr;
  for (const ParsedObject& object : parsed->objects) {
    if (&object == picked || !geometry.Contains(place_cell) || !object.mask.at<uint8_t>(place_cell)) continue;
    if (object.object.id == detected.place_object_id) {
      placed_on = &object;
      break;
    }
    if (placed_on == nullptr || cv::countNonZero(object.mask) < cv::countNonZero(placed_on->mask)) placed_on = &object;
  }

  GroundingResult result;
  const double pick_height = MedianAround(heightmap.height, picked->mask, pick_cell, 1);
  result.pick.position_m = geometry.PixelCenterToWorld(decision.pick_px.y, decision.pick_px.x, pick_height);
  result.pick.yaw_rad = picked->object.pose.yaw_rad;
  const double object_height = ObjectHeight(*picked);
  const double radius_m = 0.3 * std::max(picked->object.size_x_m, picked->object.size_y_m);
  const int radius_px = std::max(1, static_cast<int>(std::lround(radius_m / pixel)));
  const double surface = SurfaceHeight(heightmap, picked->mask, place_cell, radius_px);
  result.place.position_m =
      geometry.PixelCenterToWorld(decision.place_px.y, decision.place_px.x, surface + object_height);
  const int rotations = model_.network->shape().rotations;
  result.place.yaw_rad =
      geometry::WrapAngle(result.pick.yaw_rad + 2.0 * M_PI * decision.rotation_bin / rotations, 2.0 * M_PI);
  result.object_height_m = object_height;
  result.object_size_x_m = picked->object.size_x_m;
  result.object_size_y_m = picked->object.size_y_m;
  result.pick_object_id = picked->object.id;
  result.place_object_id = placed_on != nullptr ? placed_on->object.id : detected.place_object_id;
  result.confidence = std::clamp(
      std::cbrt(decision.pick_probability * decision.place_probability * decision.rotation_probability), 0.0, 1.0);
  const cv::Mat whole(geometry.size(), CV_8UC1, cv::Scalar(255));
  result.pick_mask = pick_mask.empty() ? whole : pick_mask;
  result.place_mask = target_mask.empty() ? whole : target_mask;
  result.refined = refined;
  clock.Lap("conversions");
  if (request.want_affordance_maps) {
    stage = "affordance_maps";
    cv::Mat pick_map, place_map;
    cv::resize(decision.pick_map, pick_map, cv::Size(2 * decision.pick_map.cols, 2 * decision.pick_map.rows), 0, 0, cv::INTER_NEAREST);
    cv::resize(decision.place_map, place_map, cv::Size(2 * decision.place_map.cols, 2 * decision.place_map.rows), 0, 0, cv::INTER_NEAREST);
    const cv::Rect grid(0, 0, geometry.cols(), geometry.rows());
    result.pick_affordance = MaxPoolDownsample(pick_map(grid).clone(), request.affordance_downsample);
    result.place_affordance = MaxPoolDownsample(place_map(grid).clone(), request.affordance_downsample);
    clock.Lap("affordance_maps");
  }
  return result;
}

}  // namespace exs2d::grounding::learned
