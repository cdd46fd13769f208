// Internal to exs2d::common::demos: file I/O and the two PNG encodings of the exs2d-demos format
// (README.md): colour as an 8-bit 3-channel PNG (stored B, G, R as OpenCV writes it, so any viewer shows the
// right colours; decoded back to RGB), depth as a 16-bit 1-channel PNG of round(depth_m / kDepthScaleM).
//
// Errors: INTERNAL for an OS failure writing (path and errno text); NOT_FOUND for a missing file; DATA_LOSS
// for an unreadable file, PNG bytes that do not decode, or a decoded image of the wrong type; INVALID_ARGUMENT
// (naming `field`) for images the format cannot hold. No exception escapes (cv::Exception is caught).
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_DEMOS_DEMO_FILES_H_
#define EXS2D_COMMON_DEMOS_DEMO_FILES_H_

#include <string>

#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::demos::internal {

// Writes (truncating) `path`. With `atomic`, writes "<path>.tmp" and renames it over `path`.
absl::Status WriteFile(const std::string& path, absl::string_view bytes, bool atomic = false);
// Reads the whole file; `name` is how errors call it (the path relative to the dataset).
absl::StatusOr<std::string> ReadFile(const std::string& path, absl::string_view name);

// CV_8UC3 RGB -> PNG bytes.
absl::StatusOr<std::string> EncodeColorPng(const cv::Mat& rgb, absl::string_view field);
// CV_32FC1 meters -> 16-bit PNG bytes; 0/NaN/inf -> 0; negative or over 65535 steps: INVALID_ARGUMENT.
absl::StatusOr<std::string> EncodeDepthPng(const cv::Mat& depth_m, absl::string_view field);
// PNG bytes -> CV_8UC3 RGB / CV_32FC1 meters. `name` names the file in errors.
absl::StatusOr<cv::Mat> DecodeColorPng(absl::string_view bytes, absl::string_view name);
absl::StatusOr<cv::Mat> DecodeDepthPng(absl::string_view bytes, absl::string_view name);

}  // namespace exs2d::demos::internal

#endif  // EXS2D_COMMON_DEMOS_DEMO_FILES_H_
