// A recorded RGB-D session on disk: what RecordingCamera writes and ReplayCamera reads, so the hardware path
// can run end to end on recorded frames. Layout of the folder:
//   session.yaml          format: exs2d-rgbd-session/1, the colour intrinsics (width_px, height_px, fx_px,
//                         fy_px, cx_px, cy_px, depth_range_m), depth_scale_m, and frames: a list of
//                         {color: <file>, depth: <file>, time_unix_ns: <exposure time>}
//   color_NNNNNN.png      8-bit colour (PNG's own RGB order)
//   depth_NNNNNN.png      16-bit single channel, registered to the colour image, units of depth_scale_m, 0 = none
// session.yaml is rewritten (to a temporary file, then renamed) after every frame, so a recording cut short is
// still a valid session of the frames written so far.
//
// Units: depth in meters in CapturedFrame, depth_scale_m (default 0.001: millimetres) in the PNG; depth beyond
// 65535 units is written as 0 (no depth) rather than clipped to a wrong value.
//
// Thread-safety: SessionWriter is not thread-safe (RecordingCamera serializes); LoadSession is a pure function.
// Status codes: LoadSession: NOT_FOUND (no session.yaml), INVALID_ARGUMENT naming the key for a malformed file,
// NOT_FOUND naming a missing frame file, DATA_LOSS for an unreadable or wrong-sized image. SessionWriter:
// INTERNAL naming the path when a file cannot be written; INVALID_ARGUMENT for a frame of another size.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_SESSION_FOLDER_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_SESSION_FOLDER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/camera_intrinsics.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway::camera {

inline constexpr char kSessionFormat[] = "exs2d-rgbd-session/1";

struct SessionFrameEntry {
  std::string color_file;  // Relative to the folder.
  std::string depth_file;
  absl::Time exposure_time;
};

struct Session {
  std::string folder;
  geometry::CameraIntrinsics intrinsics;  // The pose is not recorded: the cell file gives it.
  double depth_scale_m = 0.001;
  std::vector<SessionFrameEntry> frames;
};

absl::StatusOr<Session> LoadSession(const std::string& folder);

// Reads one frame's images (colour RGB, depth meters).
absl::StatusOr<CapturedFrame> LoadSessionFrame(const Session& session, size_t index);

class SessionWriter final {
 public:
  // Creates the folder (and parents) when missing; refuses a folder that already holds a session.
  static absl::StatusOr<std::unique_ptr<SessionWriter>> Create(const std::string& folder,
                                                               double depth_scale_m = 0.001);

  // Writes the images and appends the frame to session.yaml. The first frame fixes the intrinsics.
  absl::Status Append(const CapturedFrame& frame);

  size_t frame_count() const { return session_.frames.size(); }

 private:
  explicit SessionWriter(Session session) : session_(std::move(session)) {}
  absl::Status WriteIndex();

  Session session_;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_SESSION_FOLDER_H_
