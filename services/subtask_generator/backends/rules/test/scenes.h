// Small hand-built scenes of the four task families for the rules-backend tests.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TEST_SCENES_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TEST_SCENES_H_

#include <string>

#include "common/domain/scene.h"

namespace exs2d::subtask::testing {

inline domain::SceneObject Object(std::string id, domain::ObjectCategory category, std::string color,
                                  std::string label, double x, double y, double size = 0.04) {
  domain::SceneObject object;
  object.id = std::move(id);
  object.category = category;
  object.color = std::move(color);
  object.label = std::move(label);
  object.pose = {x, y, 0.0};
  object.size_x_m = size;
  object.size_y_m = size;
  object.size_z_m = category == domain::ObjectCategory::kZone ? 0.001 : 0.04;
  object.top_height_m = object.size_z_m;
  return object;
}

// Family (a): three blocks, one green zone at (0.5, 0.3).
inline domain::SceneDescription StackScene() {
  using C = domain::ObjectCategory;
  domain::SceneDescription scene;
  scene.objects = {Object("block_blue", C::kBlock, "blue", "", 0.40, -0.20),
                   Object("block_red", C::kBlock, "red", "", 0.50, 0.20),
                   Object("block_yellow", C::kBlock, "yellow", "", 0.60, -0.40),
                   Object("zone_green", C::kZone, "green", "", 0.50, 0.30, 0.12)};
  return scene;
}

// Family (b): three colour-matched pairs, a distractor bowl and a distractor block.
inline domain::SceneDescription BowlScene() {
  using C = domain::ObjectCategory;
  domain::SceneDescription scene;
  scene.objects = {Object("block_red", C::kBlock, "red", "", 0.30, -0.30),
                   Object("block_blue", C::kBlock, "blue", "", 0.35, 0.00),
                   Object("block_gray", C::kBlock, "gray", "", 0.40, 0.30),
                   Object("block_purple", C::kBlock, "purple", "", 0.45, 0.40),
                   Object("bowl_blue", C::kBowl, "blue", "", 0.60, -0.30, 0.12),
                   Object("bowl_red", C::kBowl, "red", "", 0.60, 0.00, 0.12),
                   Object("bowl_gray", C::kBowl, "gray", "", 0.60, 0.30, 0.12),
                   Object("bowl_green", C::kBowl, "green", "", 0.70, 0.40, 0.12)};
  return scene;
}

// "put the red blocks in a blue bowl": two red blocks, two blue bowls, distractors.
inline domain::SceneDescription RedInBlueScene() {
  using C = domain::ObjectCategory;
  domain::SceneDescription scene;
  scene.objects = {Object("block_red_0", C::kBlock, "red", "", 0.30, -0.30),
                   Object("block_red_1", C::kBlock, "red", "", 0.30, 0.30),
                   Object("block_green", C::kBlock, "green", "", 0.40, 0.00),
                   Object("bowl_blue_0", C::kBowl, "blue", "", 0.65, -0.30, 0.12),
                   Object("bowl_blue_1", C::kBowl, "blue", "", 0.65, 0.30, 0.12),
                   Object("bowl_yellow", C::kBowl, "yellow", "", 0.50, 0.00, 0.12)};
  return scene;
}

// Family (c): letters with and without a horizontal mirror axis, one blue zone.
inline domain::SceneDescription LetterScene() {
  using C = domain::ObjectCategory;
  domain::SceneDescription scene;
  scene.objects = {Object("letter_E", C::kLetter, "red", "E", 0.30, -0.30),
                   Object("letter_R", C::kLetter, "green", "R", 0.35, 0.00),
                   Object("letter_B", C::kLetter, "yellow", "B", 0.40, 0.30),
                   Object("letter_A", C::kLetter, "purple", "A", 0.45, -0.10),
                   Object("letter_O", C::kLetter, "orange", "O", 0.50, 0.10),
                   Object("zone_blue", C::kZone, "blue", "", 0.65, 0.00, 0.12)};
  return scene;
}

// Family (d): a kit with two E holes (hole_0 at larger y is "left" in the default view, hole_2 "right"), a
// plus, a star and a ring hole; pieces.
inline domain::SceneDescription KitScene() {
  using C = domain::ObjectCategory;
  domain::SceneDescription scene;
  scene.objects = {Object("kit", C::kKit, "brown", "", 0.50, 0.25, 0.28),
                   Object("hole_0", C::kKitHole, "", "E", 0.455, 0.34),
                   Object("hole_1", C::kKitHole, "", "plus", 0.455, 0.25),
                   Object("hole_2", C::kKitHole, "", "E", 0.455, 0.16),
                   Object("hole_3", C::kKitHole, "", "star", 0.545, 0.295),
                   Object("hole_4", C::kKitHole, "", "ring", 0.545, 0.205),
                   Object("piece_red_E", C::kKitPiece, "red", "letter E", 0.35, -0.30),
                   Object("piece_blue_E", C::kKitPiece, "blue", "letter E", 0.45, -0.30),
                   Object("piece_green_plus", C::kKitPiece, "green", "plus", 0.55, -0.30),
                   Object("piece_yellow_star", C::kKitPiece, "yellow", "star", 0.65, -0.30),
                   Object("piece_purple_ring", C::kKitPiece, "purple", "ring", 0.60, -0.10)};
  return scene;
}

}  // namespace exs2d::subtask::testing

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TEST_SCENES_H_
