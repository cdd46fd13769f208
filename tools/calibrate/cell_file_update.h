// Writing a calibration into the cell file itself: the pose and intrinsics keys of the file's top-level
// `camera:` block are replaced by those exs2d_calibrate computed (CameraBlockYaml's text), and everything
// else is kept as it was, byte for byte: the camera's `driver:` block, the other sections, and the comments
// (a lab's cell file is documentation too, which a YAML round trip would lose). The calibration's own comment
// lines (the command and its errors, the distortion) replace those of an earlier calibration.
//
// Thread-safety: pure functions.
// Status codes: INVALID_ARGUMENT when the file has no top-level block-style `camera:` mapping, or the block
// text is not CameraBlockYaml's shape (a `camera:` line, then two-space-indented lines).
#ifndef EXS2D_TOOLS_CALIBRATE_CELL_FILE_UPDATE_H_
#define EXS2D_TOOLS_CALIBRATE_CELL_FILE_UPDATE_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::calibrate {

// The keys of the camera block that a calibration sets.
inline constexpr const char* kCalibratedCameraKeys[] = {"position_m", "quaternion_wxyz", "width_px",
                                                        "height_px",  "fx_px",           "fy_px",
                                                        "cx_px",      "cy_px",           "depth_range_m"};

absl::StatusOr<std::string> ReplaceCameraBlock(absl::string_view cell_yaml, absl::string_view block);

}  // namespace exs2d::calibrate

#endif  // EXS2D_TOOLS_CALIBRATE_CELL_FILE_UPDATE_H_
