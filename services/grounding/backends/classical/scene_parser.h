// Classical scene parsing: heightmap → objects. Pixels are named by the nearest palette or background
// colour in Lab; connected regions of one colour become objects whose category comes from their geometry
// (kit: a large flat brown plate; kit holes: dark regions inside it, or a piece lying on the plate together
// with the marking fragments around it, read as the hole of the piece's shape; zone: a thin hollow square
// outline; bowl:
// a region wider than bowl_min_size; block: a ~4 cm square; letter / kit piece: anything else piece-sized,
// labelled by 36-rotation template matching), and whose pose, height and size are measured on the
// heightmap. It never reads simulator ground truth: only pixels.
//
// Family carry-tray-to-stand (issue 16): a tray is a kit piece labelled "tray": one colour's region, long
// (tray_min_length_m..tray_max_length_m) and narrow, whose middle is a plate and whose two ends rise at
// least tray_min_handle_rise_m above it (the handles, ParsedObject::handles), on the table or on a stand. Its
// pose is its rectangle's centre, its yaw along its length (modulo a half turn). A stand is a zone labelled
// "stand": two flat-topped pedestals of one colour, each a block-wide bar, side by side stand_min_span_m..
// stand_max_span_m apart and across the line between them. Its pose is their midpoint, its yaw along that
// line (modulo a half turn), its size the span over both and the pedestals' length, its top theirs.
//
// Family fold-cloth (issue 16): a cloth is a kit piece labelled "cloth": one colour's region filling at
// least 70 % of its rectangle (a folded cloth's bend is ragged and shaded: 78 % on fold-cloth seed 1000),
// whose longer side is at least cloth_min_length_m and shorter side at least 0.45 x that (a square, or a
// square folded in half), at most cloth_max_height_m high (the 90th percentile of its heights).
// Its pose is its rectangle's centre and yaw (modulo a quarter turn), its size the rectangle's, its top the
// median height; its corners are the rectangle's corners.
//
// Frames: world frame, meters, radians (see grounder.h). Thread-safety: immutable after Create; Parse is
// const and safe concurrently.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_PARSER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_PARSER_H_

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/domain/scene.h"
#include "services/grounding/backends/classical/classical_config.h"
#include "services/grounding/backends/classical/shape_matcher.h"
#include "services/grounding/perception/color_palette.h"
#include "services/grounding/perception/heightmap.h"

namespace exs2d::grounding {

struct ParsedObject {
  domain::SceneObject object;
  cv::Mat mask;            // Grid-sized CV_8U footprint (bowls and zones: the whole area they enclose).
  cv::Rect box;            // Bounding box of the mask.
  double score = 1.0;      // Detection confidence in [0, 1].
  int color_index = -1;    // Palette index, -1 for none (kit holes).
  double symmetry_period_rad = 2 * M_PI;  // Rotational symmetry of the footprint.
  Eigen::Vector2d centroid_xy_m = Eigen::Vector2d::Zero();  // Centroid of the visible footprint.
  // A tray's handles: the heightmap cell at the centre of each one's top and that top's height (heightmap
  // height, as ParsedScene::heightmap). Empty for anything else.
  struct Handle {
    cv::Point pixel;
    double top_height_m = 0.0;
  };
  std::vector<Handle> handles;
};

struct ParsedScene {
  Heightmap heightmap;
  cv::Mat color_class;  // CV_16S: palette index, kBackground, kNoMatch or kUnseen.
  std::vector<ParsedObject> objects;
};

class SceneParser {
 public:
  static constexpr int16_t kBackground = -1;
  static constexpr int16_t kNoMatch = -2;
  static constexpr int16_t kUnseen = -3;

  // INVALID_ARGUMENT for a bad workspace, palette or shape table.
  static absl::StatusOr<std::unique_ptr<SceneParser>> Create(const ClassicalConfig& config);

  // Heightmap of `observation` on `geometry` (whose pixel size must be config().pixel_size_m), then
  // ParseHeightmap. INVALID_ARGUMENT for a bad observation.
  absl::StatusOr<ParsedScene> Parse(const Observation& observation, const HeightmapGeometry& geometry) const;
  // Parses any heightmap with this parser's pixel size (the full grid or a crop of it, see CropHeightmap).
  ParsedScene ParseHeightmap(Heightmap heightmap) const;
  cv::Mat ClassifyColors(const Heightmap& heightmap) const;

  // The natural-language description e_t of parsed objects (positions, stacking, containment).
  std::string Describe(const std::vector<ParsedObject>& objects) const;
  // Id of the object (of a container category) that holds `object`, or "" (bowl, zone, kit hole).
  std::string ContainerOf(const ParsedObject& object, const std::vector<ParsedObject>& objects) const;

  const ColorPalette& palette() const { return palette_; }
  const ShapeMatcher& matcher() const { return *matcher_; }
  const ClassicalConfig& config() const { return config_; }
  std::vector<std::string> ColorNames() const;

 private:
  SceneParser(ClassicalConfig config, ColorPalette palette, std::vector<cv::Vec3f> background_labs,
              std::unique_ptr<ShapeMatcher> matcher, std::vector<int16_t> lut)
      : config_(std::move(config)), palette_(std::move(palette)),
        background_labs_(std::move(background_labs)), matcher_(std::move(matcher)), lut_(std::move(lut)) {}

  void FindKits(ParsedScene& scene, cv::Mat& used) const;
  void FindZones(ParsedScene& scene, cv::Mat& used) const;
  void FindStands(ParsedScene& scene, cv::Mat& used) const;
  // A tray made of `region` (one colour's solid region; `filled` without its holes), or nullopt.
  std::optional<ParsedObject> TrayOf(const ParsedScene& scene, const cv::Mat& region, const cv::Mat& filled,
                                     int color) const;
  // A cloth made of `region` (`filled` without its holes; `heights` its cells'), or nullopt.
  std::optional<ParsedObject> ClothOf(const ParsedScene& scene, const cv::Mat& region, const cv::Mat& filled,
                                      const std::vector<float>& heights, int color) const;
  void FindSolids(ParsedScene& scene, cv::Mat& used, bool kit_present) const;
  void FinishObject(const ParsedScene& scene, ParsedObject& object) const;
  void AssignIds(std::vector<ParsedObject>& objects) const;

  ClassicalConfig config_;
  ColorPalette palette_;
  std::vector<cv::Vec3f> background_labs_;
  std::unique_ptr<ShapeMatcher> matcher_;
  std::vector<int16_t> lut_;  // 32x32x32 RGB → colour class.
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SCENE_PARSER_H_
