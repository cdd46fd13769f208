// Plain C++ types of the MuJoCo simulation backend: world configuration, scene objects, round commands
// (joint trajectories + suction events), feedback and camera frames. No protobuf and no MuJoCo types here:
// the gateway's gRPC adapter converts these at its edge.
//
// Frames and units: the world (cell) frame of docs/architecture.md §4 (origin on the table surface, z up); SI units
// (meters, radians, seconds, kilograms). Quaternions are unit quaternions (Eigen stores x, y, z, w; the
// wire order w, x, y, z is the adapter's business). Joint values are the robot's angles in radians, in the
// URDF's joint order from base to tool.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TYPES_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TYPES_H_

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/geometry/camera_intrinsics.h"

namespace exs2d::arm_gateway::sim {

// A rigid transform: the pose of a child frame in a parent frame.
struct Pose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// A box: its centre and orientation in a parent frame, and its full extents along its own axes.
struct SimBox {
  Pose pose;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  bool collides = true;                   // false: visual only (markings such as a zone's outline)
};

// A static box in the world frame (fixture, wall, mast): collides with objects, never moves.
struct SimObstacle {
  std::string name;
  SimBox box;  // pose in the world frame
};

// A square cloth (issue 16, task h): a MuJoCo 2.2.2 `<composite type="cloth">` of count x count sphere
// nodes, spacing_m apart, joined by the composite's "main" joints into one kinematic tree rooted at the
// centre node, drawn as a skin (a continuous surface; the node spheres are not drawn). Node (i, j) lies at
// ((i - c) spacing, (j - c) spacing, node_radius_m) in the object frame, c = (count - 1) / 2; i runs along
// the object's x axis. The object frame is the cloth's bottom (the centre node's frame lowered by
// node_radius_m), so a flat cloth on the table is at z = 0, as every object's bottom.
// Suction grips the node nearest the cup tip (within suction_attach_distance_m of its sphere), rigidly.
// What was measured to behave: services/arm_gateway/backends/sim/README.md ("Cloth").
struct SimClothSpec {
  int count = 0;                 // nodes per side; odd, 3..15; 0: not a cloth
  double spacing_m = 0.0275;     // between neighbouring nodes (> 0)
  double node_radius_m = 0.004;  // sphere of each node (> 0, < spacing_m / 2)
  double joint_damping = 0.001;  // N m s / rad on every main joint (>= 0)
  // ObjectState ids reported for the four corner nodes, in the order (0, 0), (0, count-1), (count-1, 0),
  // (count-1, count-1); empty entries are not reported.
  std::array<std::string, 4> corner_state_ids;
};

// One task object. Movable objects are free bodies that suction can pick; fixed ones (bowls, zones, kits)
// are static bodies welded to the world.
struct SimObjectSpec {
  std::string id;                         // unique within the episode, e.g. "block_red_0"
  bool movable = true;
  std::vector<SimBox> boxes;              // the object's shape, in the object frame; at least one
  std::array<double, 4> rgba{0.5, 0.5, 0.5, 1.0};  // linear 0..1 colour
  double mass_kg = 0.0;                   // total mass; movable objects only (> 0)
  double friction = 0.5;                  // Coulomb sliding friction (> 0; >= 0 for fixed objects)
  Pose pose;                              // the object frame in the world frame
  // false (the default): suction holds the object rigidly (position and orientation). true: the cup holds
  // the grip point but no torque, as a ball joint at the cup tip: a long object (a tray held by one handle)
  // hangs and swings from it instead of being cantilevered by a 2 cm cup.
  bool suction_pivots = false;
  // cloth.count > 0: the object is a cloth (movable; mass_kg spread over its nodes, friction per node);
  // `boxes` then only describe its footprint for the caller and are not built.
  SimClothSpec cloth;
};

// A parallel gripper in place of the suction cup (cell `end_effector: parallel_gripper`): two fingers on
// slide joints along the tool frame's x axis, each driven by a force-limited position actuator; objects are
// held by contact friction only (no weld). Frame: the tool frame sits between the finger tips, the fingers
// extend finger_length_m back along its -z axis. Meters, seconds.
struct SimParallelGripperSpec {
  double stroke_m = 0.07;  // widest opening between the finger pads (each finger travels half)
  double finger_length_m = 0.04;
  double finger_width_m = 0.02;       // across the closing direction (tool y)
  double finger_thickness_m = 0.008;  // along the closing direction (tool x)
  double settle_s = 0.5;              // a tool event holds the round's clock this long while the fingers move
};

// One arm of the cell, built from a URDF chain base_link -> tool_frame.
struct SimArmSpec {
  std::string name;                       // "left", "right"; unique
  std::string urdf_xml;                   // URDF document text (the caller reads the file)
  std::string base_link = "base_link";
  std::string tool_frame = "tool_tip";    // suction cup tip; its z axis points out of the cup
  Pose base_pose;                         // base_link in the world frame
  std::vector<double> park_joints_rad;    // joints after every reset; one per revolute joint, or empty for
                                          // the middle of the joint limits
  bool has_parallel_gripper = false;      // false: the suction cup
  SimParallelGripperSpec gripper;         // only with has_parallel_gripper
};

// A pinhole RGB-D camera. The pose is that of the optical frame (x right, y down, z along the view).
struct SimCameraSpec {
  Pose pose;
  // The pinhole (fx_px must equal fy_px: square pixels, what OpenGL can render) and the rendered depth range:
  // depth_min_m and depth_max_m are the near and far clipping planes (0 < near < far).
  geometry::CameraIntrinsics intrinsics{640, 480, 450.0, 450.0, 320.0, 240.0, 0.01, 10.0};
  double color_noise_stddev = 0.0;        // Gaussian, in 0..255 colour units; 0 = none
  double depth_noise_stddev_m = 0.0;      // Gaussian; 0 = none
};

// Physics and controller settings. The defaults are tuned for the Pro 630 model and 0.01-0.05 kg blocks.
struct SimPhysicsOptions {
  double timestep_s = 0.002;
  double control_period_s = 0.004;        // setpoint update period; a multiple of timestep_s
  double feedback_period_s = 0.05;        // progress callback period (simulated time)
  double joint_position_gain = 2000.0;    // N m / rad, per joint position actuator
  double joint_velocity_gain = 40.0;      // N m s / rad, velocity feed-forward actuator
  double joint_armature = 0.15;           // kg m^2, reflected rotor inertia per joint (stabilises stiff gains)
  double joint_damping = 1.0;             // N m s / rad, viscous joint friction
  double suction_attach_distance_m = 0.005;  // tip-to-object-surface distance at which suction grips
  double settle_linear_speed_m_per_s = 5e-3;  // a round ends when every free body is slower than this...
  double settle_angular_speed_rad_per_s = 5e-2;
  double settle_window_s = 0.05;          // ...for this long (a just-released block is briefly at rest)
  double max_settle_time_s = 3.0;         // bound on the settling phase after the last command
  double max_round_duration_s = 600.0;    // longest accepted command (simulated time)
  double stop_rest_speed_rad_per_s = 1e-2;  // after a stop, the arms brake until every joint is slower...
  double max_stop_brake_s = 0.5;          // ...or this much simulated time has passed
  double stop_brake_damping_ratio = 2.5;  // brake damping per joint while stopping: 1 = critical
  double table_friction = 0.5;
  // Parallel-gripper fingers (SimParallelGripperSpec). The finger pads grip with gripper_force_n (the
  // position actuator's force limit, reached once a pad presses on the object) and a Coulomb friction of
  // gripper_friction with torsional friction (condim 4, so a held block cannot pivot about the line between
  // the pads): 2 x 1.0 x 5 N = 10 N of friction against 0.1 N for a 10 g block, enough for the arms'
  // accelerations (a few m/s^2) with a wide margin, so a held block follows the tool without slipping.
  double gripper_force_n = 5.0;
  double gripper_position_gain = 300.0;  // N / m, finger position actuator
  double gripper_damping = 10.0;         // N s / m, per finger slide joint
  double gripper_armature_kg = 0.05;     // reflected mass of each finger drive (keeps explicit Euler stable)
  double gripper_finger_mass_kg = 0.02;
  double gripper_friction = 1.0;
  double gripper_torsional_friction = 0.01;  // m
  int gripper_noslip_iterations = 20;        // MuJoCo noslip solver, in cells with a gripper only (0..100)
};

// Test hook for the "a faulted arm is dropped" paths of the clients (gateway keys sim.fault_injection.*):
// once `after_rounds` rounds have completed since the last Reset, the next round in which `arm` moves
// faults that arm halfway through its trajectory (it stops, drops what it holds, and reports the fault
// until the next Reset). Fires once per episode. Empty `arm`: off.
struct SimFaultInjection {
  std::string arm;
  int after_rounds = 0;                   // >= 0
};

// Everything needed to build one simulated cell. Objects come per episode (SimWorld::Reset).
struct SimWorldConfig {
  std::vector<SimArmSpec> arms;
  SimBox table;                           // world frame; its top face is usually z = 0
  std::vector<SimObstacle> obstacles;
  SimCameraSpec camera;
  SimPhysicsOptions physics;
  SimFaultInjection fault_injection;
};

// ---- Round commands ----

struct JointWaypoint {
  double time_s = 0.0;                    // since the start of the round (shared clock of all arms)
  std::vector<double> positions_rad;
};

// Setpoints are linearly interpolated between waypoints; before the first waypoint they ramp from the
// arm's joints at the start of the round; after the last they hold it.
struct ArmTrajectory {
  std::string arm;
  std::vector<JointWaypoint> waypoints;   // strictly increasing times
};

// A tool event. Suction: on = grip whatever the cup touches (now or later), off = release. Parallel gripper:
// on = close the fingers, off = open them; the round's clock then holds for the gripper's settle_s (every
// arm keeps its setpoint) while the fingers move, as the Pro 630 driver waits for its gripper.
struct SuctionEvent {
  double time_s = 0.0;  // since the start of the round (the trajectories' clock)
  std::string arm;
  bool on = false;
};

struct RoundCommand {
  std::vector<ArmTrajectory> trajectories;  // at most one per arm; arms not listed hold their joints
  std::vector<SuctionEvent> suction_events;
  double max_settle_time_s = -1.0;          // bound on the settling phase; < 0: physics.max_settle_time_s
};

// ---- State and feedback ----

struct ArmState {
  std::string name;
  std::vector<double> positions_rad;
  std::vector<double> velocities_rad_per_s;
  Pose tool_pose;              // tool frame (cup tip, or between the finger tips) in the world frame
  bool suction_on = false;     // parallel gripper: fingers commanded closed
  std::string held_object_id;  // empty when nothing is held (gripper: an object both pads touch)
  bool moving = false;                    // following its trajectory in the running round
  bool faulted = false;                   // until the next Reset (fault injection)
  std::string fault_reason;
};

struct ObjectState {
  std::string id;
  bool movable = true;
  Pose pose;                              // object frame in the world frame
  Eigen::Vector3d linear_velocity_m_per_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_per_s = Eigen::Vector3d::Zero();
};

struct RoundProgress {
  double round_time_s = 0.0;              // simulated time since the start of the round
  std::vector<ArmState> arms;
};

using ProgressCallback = std::function<void(const RoundProgress&)>;

struct RoundResult {
  double duration_s = 0.0;                // simulated time the round took, settling included
  double motion_time_s = 0.0;             // until the last waypoint / suction event (or the stop)
  double settle_time_s = 0.0;             // duration_s - motion_time_s
  bool stopped = false;                   // the stop flag ended the round early
  // Stopped rounds: simulated time from the stop to every arm joint slower than
  // physics.stop_rest_speed_rad_per_s (the arms brake on the real dynamics; their velocities are then zeroed).
  double stop_to_rest_s = 0.0;
  bool settled = false;                   // every free body came to rest within max_settle_time_s
  std::vector<ArmState> arms;             // faulted = true for an arm that faulted in this round
};

// One rendered observation. Row 0 is the top image row; pixel (u, v) = (column, row).
struct RgbdFrame {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;          // width*height*3, row-major RGB8
  std::vector<float> depth_m;             // width*height, metric depth along the optical axis (z)
  SimCameraSpec camera;                   // pose and intrinsics the frame was rendered with
  double sim_time_s = 0.0;                // world simulated time at capture
};

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_TYPES_H_
