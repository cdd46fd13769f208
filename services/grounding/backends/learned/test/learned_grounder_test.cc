// LearnedGrounder at its boundary, on the committed weights and evaluation sample (testdata/eval-sample):
// an exception thrown inside libtorch leaves as INTERNAL naming the stage, never as a throw through the
// Grounder interface; and the refinement's second pass, which keeps the first pass's pick instead of running
// the pick stream again, decides exactly what a full pass on the refined target mask decides; a gripper cell,
// which the suction demonstrations cannot serve, is refused naming the end effector.
#include "services/grounding/backends/learned/learned_grounder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <string>

#include "common/demos/demo_dataset.h"
#include "services/grounding/backends/learned/grounding_network.h"
#include "services/grounding/backends/learned/network_input.h"
#include "services/grounding/object_query.h"

namespace exs2d::grounding::learned {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr ? std::string(root) + "/" : std::string()) + relative;
}

constexpr char kDir[] = "services/grounding/backends/learned/";

class LearnedGrounderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LearnedConfig config;
    config.model_path = SourcePath(std::string(kDir) + "weights/exs2d_learned.pt");
    absl::StatusOr<std::unique_ptr<LearnedGrounder>> grounder = LearnedGrounder::Create(config);
    ASSERT_TRUE(grounder.ok()) << grounder.status();
    grounder_ = std::move(*grounder);
    absl::StatusOr<demos::DemoDataset> dataset =
        demos::DemoDataset::Open(SourcePath(std::string(kDir) + "testdata/eval-sample"));
    ASSERT_TRUE(dataset.ok()) << dataset.status();
    // The kit episode: the turn matters there, so the rotation stream and the place shift both decide.
    for (size_t e = 0; e < dataset->episodes().size(); ++e) {
      absl::StatusOr<demos::DemoEpisode> episode = dataset->ReadEpisode(e);
      ASSERT_TRUE(episode.ok()) << episode.status();
      if (episode->header.family != "assemble-kit") continue;
      const demos::DemoStep& step = episode->steps.front();
      const demos::WorkspaceBounds& w = episode->header.workspace;
      request_.observation = *ObservationFromDecoded(step.observation, "observation");
      request_.workspace = w;
      request_.subtask = step.subtask;
      request_.subtask.pick.object_id.clear();
      request_.subtask.target.object_id.clear();
      request_.instruction = episode->header.instruction;
    }
    ASSERT_FALSE(request_.subtask.id.empty()) << "no assemble-kit episode in the eval sample";
  }

  // Replaces a parameter's data in the grounder's (shared) network, e.g. by one of another shape: the file
  // loaded and was checked, so only a fault inside the backend or libtorch can make a layer misfit now.
  void ReplaceParameter(const std::string& name, const torch::Tensor& data) {
    GroundingNetwork network = grounder_->model().network;  // Shares the module.
    torch::NoGradGuard no_grad;
    for (auto& item : network->named_parameters()) {
      if (item.key() == name) {
        item.value().set_data(data);
        return;
      }
    }
    FAIL() << "no parameter " << name;
  }
  torch::Tensor Parameter(const std::string& name) {
    GroundingNetwork network = grounder_->model().network;
    for (const auto& item : network->named_parameters()) {
      if (item.key() == name) return item.value().detach().clone();
    }
    ADD_FAILURE() << "no parameter " << name;
    return {};
  }

  std::unique_ptr<LearnedGrounder> grounder_;
  GroundSubtaskRequest request_;
};

TEST_F(LearnedGrounderTest, ALibtorchErrorInAStreamIsInternalNamingTheStage) {
  ASSERT_TRUE(grounder_->GroundSubtask(request_).ok());
  // The pick FCN's first convolution now expects 4 input channels; the pick input has 5.
  const torch::Tensor pick_weight = Parameter("pick.enc1.0.weight");
  ASSERT_EQ(pick_weight.size(1), kPickInputChannels);
  ReplaceParameter("pick.enc1.0.weight", torch::zeros({pick_weight.size(0), 4, 3, 3}));
  absl::StatusOr<GroundingResult> result;
  ASSERT_NO_THROW(result = grounder_->GroundSubtask(request_));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInternal) << result.status();
  EXPECT_THAT(result.status().message(), HasSubstr("stage pick_forward"));
  EXPECT_THAT(result.status().message(), HasSubstr("libtorch error"));
  EXPECT_THAT(result.status().message(), Not(HasSubstr("\n")));

  // Restored, the pick runs; the rotation stream's target encoder now misfits instead.
  ReplaceParameter("pick.enc1.0.weight", pick_weight);
  ASSERT_TRUE(grounder_->GroundSubtask(request_).ok());
  const torch::Tensor rotation_weight = Parameter("rotation.target_encoder.0.weight");
  ReplaceParameter("rotation.target_encoder.0.weight",
                   torch::zeros({rotation_weight.size(0), rotation_weight.size(1) + 1, 3, 3}));
  ASSERT_NO_THROW(result = grounder_->GroundSubtask(request_));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInternal) << result.status();
  EXPECT_THAT(result.status().message(), HasSubstr("stage rotation_forward"));
  // Every mask mode goes through the same guard.
  for (MaskMode mode : {MaskMode::kFixed, MaskMode::kNone}) {
    GroundSubtaskRequest request = request_;
    request.mask_mode = mode;
    ASSERT_NO_THROW(result = grounder_->GroundSubtask(request));
    ASSERT_FALSE(result.ok());
    // Mask mode none may refuse the subtask's words before any stream runs (FAILED_PRECONDITION).
    if (result.status().code() == absl::StatusCode::kFailedPrecondition) continue;
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInternal) << result.status();
    EXPECT_THAT(result.status().message(), HasSubstr("stage rotation_forward"));
  }
}

TEST_F(LearnedGrounderTest, AGripperCellIsRefusedNamingTheEndEffectorAndSuctionIsGrounded) {
  // The demonstrations the model learned from are suction tool points: it has no grasp for two fingers.
  GroundSubtaskRequest request = request_;
  request.end_effector.kind = EndEffectorKind::kParallelGripper;
  request.end_effector.stroke_m = 0.07;
  request.end_effector.finger_width_m = 0.02;
  request.end_effector.finger_thickness_m = 0.008;
  request.end_effector.grasp_depth_m = 0.015;
  absl::StatusOr<GroundingResult> refused = grounder_->GroundSubtask(request);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << refused.status();
  EXPECT_THAT(refused.status().message(), HasSubstr("end_effector"));
  EXPECT_THAT(refused.status().message(), HasSubstr("suction demonstrations"));
  EXPECT_THAT(refused.status().message(), HasSubstr("classical backend"));

  for (EndEffectorKind kind : {EndEffectorKind::kSuction, EndEffectorKind::kUnspecified}) {
    request.end_effector = EndEffector{};
    request.end_effector.kind = kind;
    EXPECT_TRUE(grounder_->GroundSubtask(request).ok());
  }
}

TEST_F(LearnedGrounderTest, AMalformedStackIsInternalNotAThrow) {
  // Training's validation decodes through DecideOnStack: a stack without the target-mask channel fails in
  // libtorch (narrowing channels 4..5 of 5), which must come back as a status.
  GroundingNetwork network = grounder_->model().network;
  const torch::Tensor stack = torch::zeros({5, 64, 32});
  absl::StatusOr<LearnedDecision> decision;
  ASSERT_NO_THROW(decision = DecideOnStack(network, stack, 64, 32, {1}, true, true));
  ASSERT_FALSE(decision.ok());
  EXPECT_EQ(decision.status().code(), absl::StatusCode::kInternal) << decision.status();
  EXPECT_THAT(decision.status().message(), HasSubstr("stage half_masks"));
  ASSERT_NO_THROW(decision = DecideOnStack(network, stack, 64, 32, {1}, true, true, nullptr, "refine/"));
  ASSERT_FALSE(decision.ok());
  EXPECT_THAT(decision.status().message(), HasSubstr("stage refine/half_masks"));
}

TEST_F(LearnedGrounderTest, RefinementPassWithTheKnownPickDecidesAsAFullPass) {
  // The detection stage's masks, as GroundSubtask builds them (mask mode adaptive).
  absl::StatusOr<std::unique_ptr<ClassicalGrounder>> detection = ClassicalGrounder::Create();
  ASSERT_TRUE(detection.ok()) << detection.status();
  GroundSubtaskRequest detection_request = request_;
  detection_request.refine = false;
  absl::StatusOr<GroundingResult> detected = (*detection)->GroundSubtask(detection_request);
  ASSERT_TRUE(detected.ok()) << detected.status();
  absl::StatusOr<std::shared_ptr<const ParsedScene>> parsed =
      (*detection)->ParseScene(request_.observation, request_.workspace);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  std::vector<std::string> untaught;
  absl::StatusOr<std::vector<int64_t>> tokens =
      grounder_->model().vocabulary.EncodeForMasks(request_.subtask, untaught);
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  GroundingNetwork network = grounder_->model().network;
  const Heightmap& heightmap = (*parsed)->heightmap;
  absl::StatusOr<LearnedDecision> first =
      DecideWithNetwork(network, heightmap, detected->pick_mask, detected->place_mask, *tokens, true, true);
  ASSERT_TRUE(first.ok()) << first.status();

  // A re-segmented target that differs from the detection's (grown by 4 px): the second pass's input.
  cv::Mat refined_target;
  cv::dilate(detected->place_mask, refined_target, cv::Mat::ones(9, 9, CV_8U));
  ASSERT_GT(cv::countNonZero(refined_target), cv::countNonZero(detected->place_mask));
  absl::StatusOr<LearnedDecision> full =
      DecideWithNetwork(network, heightmap, detected->pick_mask, refined_target, *tokens, true, true);
  StageTimings timings;
  absl::StatusOr<LearnedDecision> kept =
      DecideWithNetwork(network, heightmap, detected->pick_mask, refined_target, *tokens, true, true,
                        &timings, "refine/", &*first);
  ASSERT_TRUE(full.ok()) << full.status();
  ASSERT_TRUE(kept.ok()) << kept.status();
  // The pick stream does not read the target mask: a full pass picks where the first did.
  EXPECT_EQ(full->pick_px, first->pick_px);
  EXPECT_EQ(kept->pick_px, full->pick_px);
  EXPECT_EQ(kept->pick_half_cell, full->pick_half_cell);
  EXPECT_EQ(kept->pick_probability, full->pick_probability);
  EXPECT_EQ(kept->place_px, full->place_px);
  EXPECT_EQ(kept->rotation_bin, full->rotation_bin);
  EXPECT_EQ(kept->place_probability, full->place_probability);
  EXPECT_EQ(kept->rotation_probability, full->rotation_probability);
  EXPECT_EQ(cv::norm(kept->pick_map, full->pick_map, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(kept->place_map, full->place_map, cv::NORM_INF), 0.0);
  // ... and the second pass ran no pick stream.
  bool ran_place = false;
  for (const auto& [stage, ms] : timings.stages_ms) {
    EXPECT_THAT(stage, Not(HasSubstr("pick_"))) << "the second pass ran the pick stream";
    ran_place = ran_place || stage == "refine/place_forward";
  }
  EXPECT_TRUE(ran_place);
}

// The place shift (OverlapShift) on hand-made masks: a 112 x 288 grid, a 48 px crop whose centre pixel is
// (23, 23) for a place at (x 100.5, y 50.5) (crop pixel (i, j) shows grid pixel floor(c + 1 + i - 24)).
constexpr int kCrop = 48;
torch::Tensor SquareObject(int half) {  // A (2 half + 1) px square at the crop's centre.
  torch::Tensor m = torch::zeros({kCrop, kCrop});
  m.narrow(0, 23 - half, 2 * half + 1).narrow(1, 23 - half, 2 * half + 1).fill_(1.0f);
  return m;
}
torch::Tensor SquareTarget(int row0, int col0, int size) {
  torch::Tensor t = torch::zeros({112, 288});
  t.narrow(0, row0, size).narrow(1, col0, size).fill_(1.0f);
  return t;
}

TEST(OverlapShiftTest, AnObjectAtARegionsCornerIsPulledFullyInsideItsInnerPart) {
  // A 48 px (15 cm) zone, rows and columns 40..87; a 17 px letter decided on the zone's corner pixel.
  const torch::Tensor zone = SquareTarget(40, 80, 48);
  const cv::Point2d place(80.5, 40.5);  // Pixel (row 40, col 80): the object's centre on the corner.
  const cv::Point2d shift = OverlapShift(SquareObject(8), zone, place, kCrop);
  // Inside the zone less its 2 px border: centre row and column >= 40 + 2 + 8 = 50 (the first such ring:
  // a 10 px shift on both axes), further than the ±4 px that a same-size target may move.
  EXPECT_EQ(shift, cv::Point2d(10.0, 10.0));
}

TEST(OverlapShiftTest, AnObjectInsideARegionStays) {
  const torch::Tensor zone = SquareTarget(40, 80, 48);
  EXPECT_EQ(OverlapShift(SquareObject(8), zone, cv::Point2d(100.5, 60.5), kCrop), cv::Point2d(0.0, 0.0));
}

TEST(OverlapShiftTest, ATargetOfTheObjectsSizeMovesItAtMostFourPixels) {
  // A kit hole of the piece's size, 7 px off the decided place: the shift stops at ±4 px (the FCN's cell
  // is 2 px; a larger jump would be a different place, not a refinement).
  const torch::Tensor hole = SquareTarget(42 + 7, 92, 17);  // Rows 49..65, columns 92..108.
  const cv::Point2d shift = OverlapShift(SquareObject(8), hole, cv::Point2d(100.5, 50.5), kCrop);
  EXPECT_EQ(shift, cv::Point2d(0.0, 4.0));
}

// The turn for a kit hole (MatchTurn) on a synthetic kit: the eval split's stepped triangle
// (sim/tasks/kit_shape_table.cc: rows of 60, 40 and 20 mm, 20 mm high; its origin 6.7 mm from its mask's
// centroid), picked 11 mm off its origin, its hole turned by 120°. The network's turn probabilities favour
// the keep-the-yaw turn and the turn 240°, whose masks are the triangle's near symmetries; the decided place
// is 3 px off. The grid is 3.125 mm / px, rows along +y and columns along +x (network_input.h).
constexpr int kRows = 112, kCols = 288, kRotations = 36;
constexpr double kPixelMm = 3.125;

// 1 where the triangle with its origin at (row, col) and turned by `yaw` covers a pixel centre.
torch::Tensor TriangleMask(double origin_row, double origin_col, double yaw) {
  torch::Tensor m = torch::zeros({kRows, kCols});
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int r = 0; r < kRows; ++r) {
    for (int col = 0; col < kCols; ++col) {
      const double dx = (col - origin_col) * kPixelMm, dy = (r - origin_row) * kPixelMm;
      const double x = c * dx + s * dy, y = -s * dx + c * dy;  // In the piece's frame, mm.
      const bool inside = (y >= -30 && y < -10 && std::abs(x) <= 30) ||
                          (y >= -10 && y < 10 && std::abs(x) <= 20) ||
                          (y >= 10 && y < 30 && std::abs(x) <= 10);
      if (inside) m[r][col] = 1.0f;
    }
  }
  return m;
}

struct SyntheticKit {
  torch::Tensor object_masks;  // [R, C, C] ObjectCrops' mask channel around the pick.
  torch::Tensor hole;          // [H, W]
  cv::Point2d pick_px, origin_px, hole_px, right_place_px;
  double turn = 0.0;
};

SyntheticKit TriangleKit() {
  SyntheticKit kit;
  kit.origin_px = cv::Point2d(60.0, 50.0);  // (x = column, y = row)
  kit.pick_px = cv::Point2d(62.5, 47.5);    // A half-resolution cell's centre, 11 mm off the origin.
  kit.hole_px = cv::Point2d(200.0, 60.0);
  kit.turn = 2.0 * M_PI * 12 / kRotations;  // 120°.
  torch::Tensor stack = torch::zeros({1, 6, kRows, kCols});
  stack[0][4].copy_(TriangleMask(kit.origin_px.y, kit.origin_px.x, 0.0));
  kit.hole = TriangleMask(kit.hole_px.y, kit.hole_px.x, kit.turn);
  stack[0][5].copy_(kit.hole);
  const torch::Tensor pick =
      torch::tensor({static_cast<float>(kit.pick_px.y), static_cast<float>(kit.pick_px.x)}).view({1, 2});
  kit.object_masks = ObjectCrops(stack, pick, kCrop, kRotations).select(1, kCropChannels - 1);
  // The tool place that puts the origin on the hole: the origin is carried rigidly about the pick.
  const cv::Point2d d = kit.origin_px - kit.pick_px;
  kit.right_place_px = kit.hole_px - cv::Point2d(std::cos(kit.turn) * d.x - std::sin(kit.turn) * d.y,
                                                 std::sin(kit.turn) * d.x + std::cos(kit.turn) * d.y);
  return kit;
}

// Where the piece's origin ends up for a place pixel and a turn bin.
cv::Point2d CarriedOrigin(const SyntheticKit& kit, cv::Point2d place_px, int bin) {
  const double a = 2.0 * M_PI * bin / kRotations;
  const cv::Point2d d = kit.origin_px - kit.pick_px;
  return place_px + cv::Point2d(std::cos(a) * d.x - std::sin(a) * d.y, std::sin(a) * d.x + std::cos(a) * d.y);
}

TEST(MatchTurnTest, ATrianglePickedOffItsOriginGetsTheHolesTurnAndItsOriginOnTheHole) {
  const SyntheticKit kit = TriangleKit();
  torch::Tensor probabilities = torch::full({kRotations}, 0.01f);
  probabilities[0] = 0.40f;   // Keep the yaw: the triangle turned by -120° from the hole's turn.
  probabilities[24] = 0.30f;  // 240°: the other near symmetry.
  probabilities[12] = 0.05f;
  const cv::Point2d decided = kit.right_place_px + cv::Point2d(-2.0, 3.0);

  // The network's turn with the place shift alone (the decoding before MatchTurn) leaves the origin
  // > 1 cm (3.2 px) off the hole: the masks lie on each other, the origins 2 sin 60° · 6.7 mm apart.
  const cv::Point2d old_shift = OverlapShift(kit.object_masks[0], kit.hole, decided, kCrop);
  EXPECT_GT(cv::norm(CarriedOrigin(kit, decided + old_shift, 0) - kit.hole_px), 10.0 / kPixelMm);

  const TurnMatch match = MatchTurn(kit.object_masks, kit.hole, decided, kCrop, probabilities);
  EXPECT_EQ(match.bin, 12);
  EXPECT_GT(match.iou, 0.85);  // 0.89: the raster and the bilinear crop blur the turned outline.
  // The origin on the hole to within a pixel (3 mm; the kit's tolerance is 10 mm).
  EXPECT_LE(cv::norm(CarriedOrigin(kit, decided + match.shift, match.bin) - kit.hole_px), 1.0)
      << "shift " << match.shift;
}

TEST(MatchTurnTest, TheMasksTiesAreLeftToTheNetwork) {
  // A square piece in a square hole: its quarter turns match the hole alike, so the network's favourite
  // among them is kept, not the first.
  torch::Tensor stack = torch::zeros({1, 6, kRows, kCols});
  stack[0][4].narrow(0, 42, 17).narrow(1, 52, 17).fill_(1.0f);  // Centre (row 50, col 60).
  const torch::Tensor hole = SquareTarget(52, 192, 17);         // Centre (row 60, col 200).
  const torch::Tensor pick = torch::tensor({50.0f, 60.0f}).view({1, 2});
  const torch::Tensor masks = ObjectCrops(stack, pick, kCrop, kRotations).select(1, kCropChannels - 1);
  torch::Tensor probabilities = torch::full({kRotations}, 0.01f);
  probabilities[27] = 0.5f;  // 270°.
  probabilities[4] = 0.3f;   // 40°: a poor overlap.
  const TurnMatch match = MatchTurn(masks, hole, cv::Point2d(200.0, 60.0), kCrop, probabilities);
  EXPECT_EQ(match.bin, 27);
  EXPECT_EQ(match.shift, cv::Point2d(0.0, 0.0));
}

TEST(MatchTurnTest, ARegionTargetLeavesTheTurnToTheNetwork) {
  const SyntheticKit kit = TriangleKit();
  const torch::Tensor zone = SquareTarget(20, 160, 48);  // A 15 cm zone: any turn of the piece fits.
  const TurnMatch match = MatchTurn(kit.object_masks, zone, cv::Point2d(184.0, 44.0), kCrop,
                                    torch::full({kRotations}, 1.0f / 36));
  EXPECT_EQ(match.bin, -1);
}

// A pick moved onto the mask after the place stream decided (PickOnMask) moves the tool's place by the move
// turned with the piece: MatchTurn searches each turn around that, so the piece still lands on its hole.
TEST(MatchTurnTest, APickMovedAfterThePlaceWasDecidedStillPutsTheOriginOnTheHole) {
  const SyntheticKit kit = TriangleKit();  // Its crops are cut around kit.pick_px, the moved pick.
  const cv::Point2d moved(4.0, -3.0);      // 5 px (15.6 mm): from pick_px - moved to pick_px.
  const cv::Point2d turned_move(std::cos(kit.turn) * moved.x - std::sin(kit.turn) * moved.y,
                                std::sin(kit.turn) * moved.x + std::cos(kit.turn) * moved.y);
  // The place the network decided for the pick before the move, 1 px off.
  const cv::Point2d decided = kit.right_place_px - turned_move + cv::Point2d(1.0, -1.0);
  torch::Tensor probabilities = torch::full({kRotations}, 0.01f);
  probabilities[12] = 0.30f;
  probabilities[0] = 0.20f;

  const TurnMatch match = MatchTurn(kit.object_masks, kit.hole, decided, kCrop, probabilities, moved);
  EXPECT_EQ(match.bin, 12);
  EXPECT_LE(cv::norm(CarriedOrigin(kit, decided + match.shift, match.bin) - kit.hole_px), 1.0);

  // Searched around the decided place alone, the right place lies 5 px away, outside the ±4 px search.
  const TurnMatch unaware = MatchTurn(kit.object_masks, kit.hole, decided, kCrop, probabilities);
  EXPECT_GT(cv::norm(CarriedOrigin(kit, decided + unaware.shift, unaware.bin) - kit.hole_px), 1.5);
}

// The pick on the object (PickOnMask) on the eval split's U (sim/tasks/kit_shape_table.cc: arms 15 mm wide
// at x = ±22.5 mm and a base at y = -22.5 mm, its origin in the 30 mm opening, where no part of it is).
torch::Tensor UMask(double origin_row, double origin_col) {
  torch::Tensor m = torch::zeros({kRows, kCols});
  for (int r = 0; r < kRows; ++r) {
    for (int col = 0; col < kCols; ++col) {
      const double x = (col - origin_col) * kPixelMm, y = (r - origin_row) * kPixelMm;
      const bool arm = std::abs(std::abs(x) - 22.5) <= 7.5 && std::abs(y) <= 30.0;
      const bool base = std::abs(y + 22.5) <= 7.5 && std::abs(x) <= 30.0;
      if (arm || base) m[r][col] = 1.0f;
    }
  }
  return m;
}

bool InsideWithNeighbours(const torch::Tensor& mask, cv::Point2d px) {
  const int r = static_cast<int>(std::floor(px.y)), c = static_cast<int>(std::floor(px.x));
  return mask.slice(0, r - 1, r + 2).slice(1, c - 1, c + 2).min().item<float>() > 0.5f;
}

TEST(PickOnMaskTest, APickInTheUsOpeningMovesOntoTheNearestArm) {
  const torch::Tensor u = UMask(50.0, 60.0);
  const cv::Point2d in_opening(63.5, 50.5);  // 11 mm right of the origin, 4 mm short of the right arm.
  ASSERT_EQ(u[50][63].item<float>(), 0.0f);
  const cv::Point2d moved = PickOnMask(u, in_opening);
  EXPECT_TRUE(InsideWithNeighbours(u, moved)) << moved;
  EXPECT_GT(moved.x, 60.0 + 15.0 / kPixelMm) << "onto the right arm, the nearest part";
  EXPECT_LE(cv::norm(moved - in_opening), 4.0 * std::sqrt(2.0));
}

TEST(PickOnMaskTest, APickOnTheObjectIsKeptExactly) {
  const torch::Tensor u = UMask(50.0, 60.0);
  const cv::Point2d on_arm(67.5, 45.5);  // The right arm's middle.
  EXPECT_EQ(PickOnMask(u, on_arm), on_arm);
}

TEST(PickOnMaskTest, APickOnTheEdgeMovesInsideAndAThinStrokeTakesItsNearestPixel) {
  torch::Tensor block = torch::zeros({kRows, kCols});
  block.slice(0, 40, 52).slice(1, 100, 112).fill_(1.0f);
  const cv::Point2d beside(99.5, 45.5);  // Its half-resolution cell straddles the block's left edge.
  const cv::Point2d moved = PickOnMask(block, beside);
  EXPECT_TRUE(InsideWithNeighbours(block, moved)) << moved;
  EXPECT_EQ(moved, cv::Point2d(101.0, 45.0));

  torch::Tensor stroke = torch::zeros({kRows, kCols});
  stroke.slice(0, 40, 60).slice(1, 100, 102).fill_(1.0f);  // 2 px wide: no pixel has all eight neighbours.
  EXPECT_EQ(PickOnMask(stroke, cv::Point2d(97.5, 50.5)), cv::Point2d(100.0, 50.0));
}

TEST(PickOnMaskTest, AnObjectFartherThanFourPixelsLeavesThePickWhereItWas) {
  torch::Tensor block = torch::zeros({kRows, kCols});
  block.slice(0, 40, 52).slice(1, 100, 112).fill_(1.0f);
  const cv::Point2d far(93.5, 45.5);  // 6.5 px left of the block.
  EXPECT_EQ(PickOnMask(block, far), far);
}

}  // namespace
}  // namespace exs2d::grounding::learned
