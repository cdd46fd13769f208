// Configuration of the classical grounding backend. Every value has the default of the cell in /tmp/cell.md
// and the simulated task families (docs/architecture.md §5); the service reads overrides from its YAML.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_CONFIG_H_

#include <cstdint>
#include <vector>

#include "services/grounding/backends/classical/gripper_grasp.h"
#include "services/grounding/backends/classical/shape_library.h"
#include "services/grounding/perception/color_palette.h"
#include "services/grounding/perception/heightmap.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

struct ClassicalConfig {
  // The workspace comes with each request; the grid is HeightmapGeometry::Create(workspace, pixel_size_m).
  double pixel_size_m = kRavensPixelSizeM;
  int64_t max_grid_pixels = int64_t{1024} * 1024;  // Larger workspaces are INVALID_ARGUMENT (memory bound).
  int scene_cache_capacity = 8;  // Parsed scenes kept per process (0 disables; see SceneCache).
  HeightmapOptions heightmap;
  // Object colours (names are reported) and background colours (table, hole markings: never objects).
  std::vector<NamedColor> palette = RavensTableauColors();
  // The sim's table material is rgba 0.25 grey, rendered at full light by the top-down headlight: (64, 64,
  // 64) (services/arm_gateway/backends/sim/mjcf_builder.cc); hole markings are Ravens' (0.2, 0.2, 0.2).
  std::vector<NamedColor> background = {{"table", {64, 64, 64}}, {"hole", {51, 51, 51}}};
  double lightness_weight = 0.5;
  double max_color_distance = 35.0;  // Weighted ΔE beyond which a pixel matches nothing.
  std::vector<ShapeDefinition> shapes = BuiltinShapes();
  // Geometry of the object families.
  double block_size_m = 0.04;
  double bowl_min_size_m = 0.09;
  double bowl_wall_height_m = 0.035;
  double zone_max_height_m = 0.006;
  double zone_min_size_m = 0.08;
  double kit_min_area_m2 = 0.025;
  double kit_max_height_m = 0.012;
  double min_object_area_m2 = 1.2e-4;
  // Family carry-tray-to-stand: a tray is a long flat plate with a tall handle block at each end, a stand two
  // flat-topped pedestals of one colour side by side (scene_parser.h).
  double tray_min_length_m = 0.25;
  double tray_max_length_m = 0.45;
  double tray_min_handle_rise_m =
      0.02;                       // Handles rise at least this above the plate (on the table or a stand).
  double stand_min_span_m = 0.2;  // Between the pedestals' centres.
  double stand_max_span_m = 0.45;
  // Family fold-cloth: a cloth is a large flat rectangle of one colour, its longer side at least
  // cloth_min_length_m, its shorter at least half that, its top at most cloth_max_height_m (the sim's:
  // 0.23 m square, 8 mm; folded in half 0.23 x 0.115 m, two layers and the bend); a fold's pick and place lie
  // cloth_corner_inset_m inside its corners along both edges, so the suction cup comes down on cloth
  // (scene_parser.h, classical_grounder.h).
  double cloth_min_length_m = 0.18;
  double cloth_max_height_m = 0.03;
  double cloth_corner_inset_m = 0.005;
  double kit_hole_inflate_m = 0.002;   // Hole markings are the piece footprint grown by this.
  double min_shape_score = 0.45;       // Template IoU below which a piece's label is left empty.
  // Masks and refinement.
  double fixed_mask_size_m = 0.08;     // Side of the kFixed square.
  double refine_crop_size_m = 0.12;    // Side of the refinement crops.
  // Grasps for a parallel gripper: letters and kit pieces grasped across the line GripperGraspPlanner
  // chooses from their mask (gripper_grasp.h), not at the suction point. A request's end effector (the
  // cell's, GroundSubtaskRequest::end_effector) decides, with its own stroke, finger width and thickness and
  // grasp depth; these two are the default for a request that names none. gripper_grasps true forces gripper
  // grasps there (and refuses a suction request: FAILED_PRECONDITION); false gives suction points.
  // gripper.clearance_m and contact_margin_m apply to every gripper grasp.
  bool gripper_grasps = false;
  GripperGeometry gripper;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_CLASSICAL_CONFIG_H_
