// Configuration of the rules backend (a plain struct: the service maps its YAML onto it). Every vocabulary
// list is data, not code, so a cell with other colours or shapes is a config change.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_CONFIG_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_CONFIG_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::subtask {

// Which block of a tower goes first (bottom) in family (a) stacking. Ties fall to the next key, then to
// scene order.
enum class StackOrder {
  kLargestFirst,   // Largest footprint first, then scene order (default: a stable tower, deterministic).
  kNearestFirst,   // Nearest to the tower's base first, then scene order.
  kFarthestFirst,  // Farthest from the base first (Ravens' oracle order), then scene order.
  kSceneOrder,     // The order of scene.objects.
};

// Which free target a pick gets when several qualify ("a blue bowl", two E holes).
enum class TargetChoice {
  kSceneOrder,  // The first free one in scene order (default: deterministic, independent of poses).
  kNearest,     // The free one nearest to the pick.
};

struct RulesBackendConfig {
  // Canonical colour names, as scene objects spell them (docs/architecture.md §5's Tableau palette).
  std::vector<std::string> colors = {"blue",   "red",  "green", "orange", "yellow", "purple",
                                     "pink",   "cyan", "brown", "gray",   "white",  "black"};
  // Other spellings and near-synonyms -> canonical colour.
  std::map<std::string, std::string> color_synonyms = {
      {"grey", "gray"}, {"violet", "purple"}, {"teal", "cyan"}, {"turquoise", "cyan"},
      {"aqua", "cyan"}, {"magenta", "pink"},  {"tan", "brown"}};
  // Shape names of kit pieces and holes (Ravens kitting shapes; letters are handled on their own).
  std::vector<std::string> shapes = {"triangle", "square", "plus",   "diamond", "pentagon", "rectangle",
                                     "flower",   "star",   "circle", "ring",    "hexagon",  "heart", "stairs"};
  // Other words -> canonical shape.
  std::map<std::string, std::string> shape_synonyms = {
      {"cross", "plus"},     {"rhombus", "diamond"}, {"disc", "circle"},   {"disk", "circle"},
      {"annulus", "ring"},   {"donut", "ring"},      {"doughnut", "ring"}, {"oblong", "rectangle"},
      {"hexagonal", "hexagon"}, {"pentagonal", "pentagon"}, {"triangular", "triangle"},
      {"staircase", "stairs"}, {"steps", "stairs"}, {"stair", "stairs"}};
  // Letters symmetric about a horizontal (top-bottom mirror) axis and about a vertical (left-right) axis.
  std::string horizontal_symmetry_letters = "BCDEHIKOX";
  std::string vertical_symmetry_letters = "AHIMOTUVWXY";
  // Letters that look the same upside down (turned by 180 degrees; sans-serif capitals).
  std::string half_turn_symmetry_letters = "HINOSXZ";
  StackOrder stack_order = StackOrder::kLargestFirst;
  TargetChoice target_choice = TargetChoice::kSceneOrder;
  // Location words ("left", "top", ...): unit directions in the world xy plane. Default: as seen by someone
  // standing behind the arms and looking along +x (the task families' convention): "top" is far (+x), "left"
  // is +y.
  double left_direction_x = 0.0;
  double left_direction_y = 1.0;
  double top_direction_x = 1.0;
  double top_direction_y = 0.0;
  // "the blocks next to the red bowl" (plural): every candidate whose centre is within this distance of the
  // reference's centre. A singular "next to" takes the nearest candidate whatever its distance.
  double next_to_max_distance_m = 0.15;
};

// Config spellings: "largest_first", "nearest_first", "farthest_first", "scene_order"; "scene_order",
// "nearest". Parse* return INVALID_ARGUMENT listing the accepted names.
absl::string_view StackOrderName(StackOrder order);
absl::StatusOr<StackOrder> ParseStackOrder(absl::string_view name);
absl::string_view TargetChoiceName(TargetChoice choice);
absl::StatusOr<TargetChoice> ParseTargetChoice(absl::string_view name);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_CONFIG_H_
