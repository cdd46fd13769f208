// Cloth probe (issue 16, task h): the cloth the cell builds (ClothBodyMjcf, the same element BuildMjcf
// emits) in a standalone MuJoCo 2.2.2 world: a table plane, two mocap bodies standing in for the suction
// cups, welded to the two near corner nodes as a suction grip welds them. Proves that the cloth lies flat,
// and folds when both near corners are carried together up, over and down onto the far corners. Prints the
// measured figures (flatness, corner distances, rest after the release, ms per physics step); they are in
// ../README.md ("Cloth").
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/sim/mjcf_builder.h"
#include "services/arm_gateway/backends/sim/mujoco_model.h"

namespace exs2d::arm_gateway::sim {
namespace {

constexpr int kCount = 9;
constexpr double kSpacingM = 0.0275;  // 8 x 2.75 cm: a 0.22 m square between the corner nodes' centres
constexpr double kTimestepS = 0.002;  // the cell's (SimPhysicsOptions::timestep_s)

SimObjectSpec Cloth() {
  SimObjectSpec cloth;
  cloth.id = "cloth";
  cloth.mass_kg = 0.04;
  cloth.friction = 0.8;
  cloth.cloth.count = kCount;
  cloth.cloth.spacing_m = kSpacingM;
  cloth.pose.position_m = Eigen::Vector3d(0.3, 0.0, 0.0);
  cloth.boxes.push_back({});
  return cloth;
}

class ClothProbe {
 public:
  void Load() {
    auto body = ClothBodyMjcf(Cloth(), 0);
    ASSERT_TRUE(body.ok()) << body.status();
    // The cell's solver settings (BuildMjcf): Euler, elliptic cones, contacts with a 0.01 s time constant.
    const std::string xml = absl::StrCat(
        "<mujoco>\n  <option timestep=\"", kTimestepS,
        "\" integrator=\"Euler\" cone=\"elliptic\"/>\n  <size njmax=\"1500\" nconmax=\"300\"/>\n"
        "  <default><geom solref=\"0.01 1\"/></default>\n"
        "  <asset><material name=\"m0\" rgba=\"0.9 0.5 0.1 1\"/></asset>\n  <worldbody>\n"
        "    <geom name=\"table\" type=\"plane\" size=\"1 1 0.1\" contype=\"2\" conaffinity=\"1\" "
        "friction=\"0.5 0.005 0.0001\"/>\n"
        "    <body name=\"cup0\" mocap=\"true\" pos=\"0.3 0.3 0.2\"/>\n"
        "    <body name=\"cup1\" mocap=\"true\" pos=\"0.3 -0.3 0.2\"/>\n",
        *body, "  </worldbody>\n  <equality>\n", "    <weld name=\"grip0\" body1=\"cup0\" body2=\"",
        MjcfNames::ClothNodeBody(0, 0, 0), "\" active=\"false\" solref=\"0.01 1\"/>\n",
        "    <weld name=\"grip1\" body1=\"cup1\" body2=\"", MjcfNames::ClothNodeBody(0, 0, kCount - 1),
        "\" active=\"false\" solref=\"0.01 1\"/>\n  </equality>\n</mujoco>\n");
    auto model = LoadMjcfFromString(xml);
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = *std::move(model);
    data_.reset(mj_makeData(model_.get()));
    mj_forward(model_.get(), data_.get());
  }

  int Node(int i, int j) const {
    return mj_name2id(model_.get(), mjOBJ_BODY, MjcfNames::ClothNodeBody(0, i, j).c_str());
  }
  Eigen::Vector3d Position(int body) const {
    return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
  }

  // Fastest node (m/s).
  double FastestNode() const {
    double fastest = 0.0;
    for (int i = 0; i < kCount; ++i) {
      for (int j = 0; j < kCount; ++j) {
        mjtNum velocity[6];
        mj_objectVelocity(model_.get(), data_.get(), mjOBJ_BODY, Node(i, j), velocity, 0);
        fastest = std::max(fastest, Eigen::Map<const Eigen::Vector3d>(velocity + 3).norm());
      }
    }
    return fastest;
  }

  void Step(double seconds) {
    const double end = data_->time + seconds;
    while (data_->time < end - 1e-9) Step();
  }
  void Step() {
    const auto start = std::chrono::steady_clock::now();
    mj_step(model_.get(), data_.get());
    wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++steps_;
  }

  // Welds cup k to the node it sits on, as SimWorld::AttachLocked does (relative pose: identity).
  void Grip(int k, int node) {
    mjModel* m = model_.get();
    const int cup = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, absl::StrCat("cup", k).c_str())];
    for (int a = 0; a < 3; ++a) data_->mocap_pos[3 * cup + a] = data_->xpos[3 * node + a];
    for (int a = 0; a < 4; ++a) data_->mocap_quat[4 * cup + a] = data_->xquat[4 * node + a];
    const int weld = mj_name2id(m, mjOBJ_EQUALITY, absl::StrCat("grip", k).c_str());
    mjtNum* eq = m->eq_data + static_cast<size_t>(weld) * mjNEQDATA;
    std::fill(eq, eq + 11, 0.0);
    eq[6] = 1.0;
    eq[10] = 1.0;
    m->eq_active[weld] = 1;
  }
  void MoveCup(int k, const Eigen::Vector3d& p) {
    const mjModel* m = model_.get();
    const int cup = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, absl::StrCat("cup", k).c_str())];
    for (int a = 0; a < 3; ++a) data_->mocap_pos[3 * cup + a] = p[a];
  }
  void ReleaseAll() {
    for (int k = 0; k < 2; ++k) {
      model_->eq_active[mj_name2id(model_.get(), mjOBJ_EQUALITY, absl::StrCat("grip", k).c_str())] = 0;
    }
  }

  double time_s() const { return data_->time; }
  double ms_per_step() const { return 1e3 * wall_s_ / std::max(steps_, 1); }
  int ncon() const { return data_->ncon; }
  bool finite() const { return std::isfinite(data_->qpos[0]) && data_->warning[mjWARN_BADQACC].number == 0; }

 private:
  MjModelPtr model_;
  MjDataPtr data_;
  double wall_s_ = 0.0;
  int steps_ = 0;
};

TEST(ClothProbeTest, LiesFlatOnTheTableForTwoSeconds) {
  ClothProbe probe;
  ASSERT_NO_FATAL_FAILURE(probe.Load());
  const double radius = Cloth().cloth.node_radius_m;
  probe.Step(2.0);
  ASSERT_TRUE(probe.finite());
  double worst_height = 0.0, worst_drift = 0.0;
  for (int i = 0; i < kCount; ++i) {
    for (int j = 0; j < kCount; ++j) {
      const Eigen::Vector3d p = probe.Position(probe.Node(i, j));
      const Eigen::Vector3d flat(0.3 + (i - kCount / 2) * kSpacingM, (j - kCount / 2) * kSpacingM, radius);
      worst_height = std::max(worst_height, std::abs(p.z() - radius));
      worst_drift = std::max(worst_drift, (p - flat).head<2>().norm());
    }
  }
  std::printf(
      "cloth %dx%d, %.4f m apart, after 2 s: every node within %.2f mm of flat height, %.2f mm of its "
      "grid point; fastest node %.2f mm/s; %d contacts; %.3f ms per %.0f ms step\n",
      kCount, kCount, kSpacingM, 1e3 * worst_height, 1e3 * worst_drift, 1e3 * probe.FastestNode(),
      probe.ncon(), probe.ms_per_step(), 1e3 * kTimestepS);
  EXPECT_LT(worst_height, 0.002);
  EXPECT_LT(worst_drift, 0.003);
  EXPECT_LT(probe.FastestNode(), 0.005);
}

// How the two cups move the near corners onto the far ones. kArc: half an ellipse over the fold line, 8 cm
// high: it folds. kLiftCarryLower: what the coordinator's round does with two tools on one object today
// (straight up by its approach height, 10 cm, level over, straight down), in thirds of the time: it drags
// the cloth (the test records by how much).
enum class FoldPath { kArc, kLiftCarryLower };

Eigen::Vector3d FoldPoint(FoldPath path, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                          double s) {
  const double eased = 0.5 - 0.5 * std::cos(M_PI * s);
  if (path == FoldPath::kArc) {
    const double angle = M_PI * eased;
    const Eigen::Vector3d middle = 0.5 * (start + goal);
    return middle - std::cos(angle) * 0.5 * (goal - start) +
           Eigen::Vector3d(0.0, 0.0, 0.08 * std::sin(angle));
  }
  const double height = 0.10;
  const double third = std::clamp(3.0 * s, 0.0, 3.0);
  if (third < 1.0) return start + Eigen::Vector3d(0.0, 0.0, height * (0.5 - 0.5 * std::cos(M_PI * third)));
  const Eigen::Vector3d up_start = start + Eigen::Vector3d(0.0, 0.0, height);
  const Eigen::Vector3d up_goal = goal + Eigen::Vector3d(0.0, 0.0, height);
  if (third < 2.0) return up_start + (0.5 - 0.5 * std::cos(M_PI * (third - 1.0))) * (up_goal - up_start);
  return up_goal - Eigen::Vector3d(0.0, 0.0, height * (0.5 - 0.5 * std::cos(M_PI * (third - 2.0))));
}

class ClothFoldTest : public ::testing::TestWithParam<FoldPath> {};

TEST_P(ClothFoldTest, FoldsWhenBothNearCornersAreCarriedOntoTheFarCornersTogether) {
  ClothProbe probe;
  ASSERT_NO_FATAL_FAILURE(probe.Load());
  probe.Step(1.0);
  const int n = kCount - 1;
  const int near[2] = {probe.Node(0, 0), probe.Node(0, n)};
  const int far[2] = {probe.Node(n, 0), probe.Node(n, n)};
  Eigen::Vector3d start[2], goal[2];
  for (int k = 0; k < 2; ++k) {
    probe.Grip(k, near[k]);
    start[k] = probe.Position(near[k]);
    // Released 1.5 cm above the far corner: the near corner comes to rest on it, one node diameter up.
    goal[k] = probe.Position(far[k]) + Eigen::Vector3d(0.0, 0.0, 0.015);
  }
  // Both cups make the same move (one translation): up, over and down onto the far corners, over 3 s.
  const double fold_s = 3.0;
  const double t0 = probe.time_s();
  while (probe.time_s() < t0 + fold_s) {
    const double s = (probe.time_s() - t0) / fold_s;
    for (int k = 0; k < 2; ++k) probe.MoveCup(k, FoldPoint(GetParam(), start[k], goal[k], s));
    probe.Step();
    ASSERT_TRUE(probe.finite()) << "diverged at " << probe.time_s() << " s";
  }
  probe.ReleaseAll();
  // How long the folded cloth takes to come to rest (every node under 5 and under 20 mm/s).
  const double release = probe.time_s();
  double under_5 = -1.0, under_20 = -1.0;
  while (probe.time_s() < release + 3.0) {
    probe.Step();
    const double v = probe.FastestNode();
    if (v >= 0.005) under_5 = -1.0;
    if (v < 0.005 && under_5 < 0.0) under_5 = probe.time_s() - release;
    if (v >= 0.02) under_20 = -1.0;
    if (v < 0.02 && under_20 < 0.0) under_20 = probe.time_s() - release;
  }
  double far_moved = 0.0;
  for (int k = 0; k < 2; ++k) {
    far_moved = std::max(far_moved, (probe.Position(far[k]) - goal[k]).head<2>().norm());
  }
  double distance[2];
  for (int k = 0; k < 2; ++k) distance[k] = (probe.Position(near[k]) - probe.Position(far[k])).norm();
  std::printf("%s: far corners dragged by up to %.1f mm; ",
              GetParam() == FoldPath::kArc ? "arc" : "lift-carry-lower", 1e3 * far_moved);
  std::printf(
      "folded: near-to-far corner distances %.1f and %.1f mm; fastest node %.1f mm/s 3 s after the "
      "release (under 20 mm/s from %.2f s, under 5 mm/s from %.2f s after it; -1: not within 3 s); "
      "%d contacts; %.3f ms per step over the whole probe\n",
      1e3 * distance[0], 1e3 * distance[1], 1e3 * probe.FastestNode(), under_20, under_5, probe.ncon(),
      probe.ms_per_step());
  EXPECT_GE(under_20, 0.0) << "the folded cloth never came to rest";
  if (GetParam() == FoldPath::kArc) {
    EXPECT_LT(distance[0], 0.02);
    EXPECT_LT(distance[1], 0.02);
    EXPECT_LT(far_moved, 0.01);
  } else {
    // Measured, not wanted: a cup lifted straight up by h at the near edge stands sqrt(L^2 + h^2) from the
    // fold line (L = 0.11 m, half the cloth), so the inextensible cloth slides toward it by 3.9 cm before the
    // carry begins, and the near corners end that far short of the far ones (README, "Cloth").
    EXPECT_GT(far_moved, 0.03);
    EXPECT_GT(distance[0], 0.03);
  }
}

INSTANTIATE_TEST_SUITE_P(Paths, ClothFoldTest, ::testing::Values(FoldPath::kArc, FoldPath::kLiftCarryLower),
                         [](const ::testing::TestParamInfo<FoldPath>& info) {
                           return std::string(info.param == FoldPath::kArc ? "Arc" : "LiftCarryLower");
                         });

}  // namespace
}  // namespace exs2d::arm_gateway::sim
