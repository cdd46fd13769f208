// The exs2d.common.v1 Image / Observation messages <-> decoded OpenCV images with validation. Every service
// that produces or reads observations (arm gateway, grounding, subtask generator) goes through here, so a
// malformed observation gets the same INVALID_ARGUMENT, naming the field, everywhere.
//
// Units: depth in meters (CV_32FC1, 0 = invalid); color RGB order (CV_8UC3). Camera pose: the optical frame
// (x right, y down, z forward) in the world frame.
// Thread-safety: free functions, no state.
#ifndef EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_
#define EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/geometry/camera_intrinsics.h"
#include "common/image/encoded_image.h"
#include "exs2d/common/v1/image.pb.h"

namespace exs2d::observation {

// A decoded RGB-D observation.
struct DecodedObservation {
  cv::Mat color_rgb8;  // CV_8UC3, RGB.
  cv::Mat depth_m;     // CV_32FC1, meters, 0 = invalid.
  geometry::CameraIntrinsics intrinsics;  // depth_max_m 0: no upper bound sent.
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
  absl::Time capture_time = absl::UnixEpoch();
  std::string cell_id;
  std::string world_id;
};

// proto enum <-> codec enum. INVALID_ARGUMENT "<field>: ..." for UNSPECIFIED or an unknown value.
absl::StatusOr<ImageEncoding> FromProto(common::v1::ImageEncoding encoding, absl::string_view field);
common::v1::ImageEncoding ToProto(ImageEncoding encoding);

// Decodes and checks an observation: both images present, same size as the intrinsics, finite positive
// focal lengths, principal point inside the image, a valid camera pose. `field` prefixes messages
// ("observation").
absl::StatusOr<DecodedObservation> Decode(const common::v1::Observation& observation, absl::string_view field,
                                          const ImageLimits& limits = {});
// Decodes only the color image (for consumers that ignore depth, e.g. a VLM proxy).
absl::StatusOr<cv::Mat> DecodeColor(const common::v1::Observation& observation, absl::string_view field,
                                    const ImageLimits& limits = {});

// Encodes an observation with the given encodings (color: JPEG, PNG or RAW_RGB8; depth: RAW_DEPTH_F32,
// RAW_DEPTH_U16_MM or PNG).
absl::StatusOr<common::v1::Observation> Encode(const DecodedObservation& observation, ImageEncoding color_encoding,
                                               ImageEncoding depth_encoding, int jpeg_quality = 90);

}  // namespace exs2d::observation

#endif  // EXS2D_COMMON_OBSERVATION_PROTO_OBSERVATION_H_
