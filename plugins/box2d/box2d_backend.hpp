// The Box2D robot back-end (docs/box2d.md): the legged robot seen from above, on ground with
// patches of different friction, loose slabs that shift under it, obstacles, random and
// scripted pushes, and a camera that samples, delays and blurs the sensor map of eq. 15.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "panservo/core/backend.hpp"
#include "panservo/core/delay_queue.hpp"
#include "panservo/core/plant.hpp"
#include "panservo/core/rng.hpp"
#include "panservo/core/sensor.hpp"
#include "panservo/scene/terrain.hpp"

class b2World;
class b2Body;
class b2FrictionJoint;
class b2MouseJoint;

namespace panservo {

struct Scene;

inline constexpr double kGravity = 9.81;  // g [m/s^2], for the normal load m g

// How the legs load the ground (docs/box2d.md, "Gait"): `smooth`, a steady force; `tripod`,
// the alternating tripods' stance forces, periodic in the stride.
enum class Gait { smooth, tripod };

struct GaitParams {
  Gait kind = Gait::smooth;    // robot.gait
  double amplitude = 0.3;      // robot.gait_amplitude: fore-aft stance force / (m g)
  double load = 0.3;           // robot.gait_load: normal load swing / (m g)
  double stride_length = 0.3;  // robot.stride_length [m]: stride frequency = leg speed / this
  double full_hz = 2.0;        // robot.gait_full_hz: stride frequency of the full amplitudes [Hz]
};

struct RobotParams {
  double length = 0.50;           // body box along the heading [m]
  double width = 0.40;            // body box across it [m]
  double mass = 8.5;              // body [kg]
  double camera_mass = 0.3;       // pan camera [kg], a disc on the pan axis
  double camera_radius = 0.05;    // its radius [m]: inertia 1/2 m r^2
  double max_drive_force = 40.0;  // fore-aft motor force limit [N]
  double max_yaw_torque = 40.0;   // yaw motor torque limit [N m]
  double yaw_lever = 0.32;        // traction's yaw torque limit is mu m g times this [m]
  double max_pan_torque = 0.5;    // pan motor torque limit [N m]
  double brake_tau = kBrakeTau;   // time constant of the safe command's brake [s]
  GaitParams gait;
};

struct CameraParams {
  FrameTiming frames;       // rate and latency (the scene's sensor.camera_hz, sensor.latency);
                            // frames are held between captures (zero-order hold)
  double noise = 0.0;       // standard deviation of each y_i [image units]
  double ydot_noise = 0.0;  // standard deviation of each ydot_i [1/s]
  double gyro_drift = 0.0;  // heading sensor drift [rad/s]: theta_measured = theta + drift t
};

// A scripted shove: `force` (world frame) and `torque` on the body during [t, t + duration).
struct Push {
  double t = 0, duration = 0;
  Vec2 force = Vec2::Zero();  // [N]
  double torque = 0;          // [N m]
};

// Random force and torque on the body: each component an Ornstein-Uhlenbeck process with
// stationary standard deviation *_std and correlation time tau.
struct RandomDisturbance {
  double force_std = 0;   // [N], per world axis
  double torque_std = 0;  // [N m]
  double tau = 0.5;       // [s]
};

struct Box2dConfig {
  SensorModel sensor;
  BodyState start;
  RobotParams robot;
  CameraParams camera;
  RandomDisturbance random;
  std::vector<Push> pushes;
  Terrain terrain;
  double physics_hz = 1000;  // sim.physics_hz
  double rate_hz = 100;      // controller.rate_hz
  std::uint64_t seed = 0;
};

// The scene's Box2D configuration (its "box2d" section, read and checked when the scene was
// loaded) with the scene's sensor, start, seed and terrain.
Box2dConfig box2d_config(const Scene& s);

class Box2dBackend final : public RobotBackend {
 public:
  explicit Box2dBackend(const Box2dConfig& cfg);
  ~Box2dBackend() override;
  Box2dBackend(const Box2dBackend&) = delete;
  Box2dBackend& operator=(const Box2dBackend&) = delete;

  const char* name() const override { return "box2d"; }
  Measurement measure() override;
  // Steps physics at physics_hz for dt with u held; `stages` is not used.
  void advance(double dt, const Command& u, CommandSource* stages) override;
  BodyState state() const override;
  double time() const override { return static_cast<double>(steps_) / cfg_.physics_hz; }
  void reset(const BodyState& start) override;

  int extra_count() const override;
  const char* extra_name(int i) const override;
  void extras(double* out) const override;

  // Slab i's pose (x, y, angle): its polygon as the scene gives it, rotated by angle about
  // the world origin and then moved by (x, y). (0, 0, 0) at t = 0.
  int movable_count() const override { return static_cast<int>(slabs_.size()); }
  Vec3 movable_pose(int i) const override;
  Vec3 movable_start(int i) const override;
  // Random disturbance, sensor noise, slab jitter or the tripod gait's starting phase.
  bool seeded() const override;

  // A mouse joint pulls the body towards the target (the GUI's shove).
  bool drag_to(const Vec2* target) override;
  const char* saturated() const override { return saturated_; }
  std::span<const char* const> saturation_kinds() const override { return kSaturationKinds; }
  static constexpr const char* kSaturationKinds[] = {"drive force", "traction", "pan torque",
                                                     "yaw traction", "yaw torque"};
  static constexpr int kSaturationCount = 5;
  // On the ground under the robot, at rest relative to it (docs/box2d.md, "Limits").
  CommandLimits command_limits() const override;
  // Live: ground friction, random disturbance force and torque.
  std::optional<double> param(std::string_view key) const override;
  bool set_param(std::string_view key, double value) override;

  const Box2dConfig& config() const { return cfg_; }
  // Index of the slab under the robot's centre, or -1.
  int slab_under_robot() const;

 private:
  using Frame = SensorFrame;
  struct Slab {
    b2Body* body = nullptr;
    b2FrictionJoint* ground = nullptr;  // to what it lies on: the ground or slab `on`
    double mass = 0, inertia = 0, friction = 0, ground_friction = 0, radius = 0;
    int on = -1;
    Vec3 start = Vec3::Zero();  // its pose at t = 0 (the jitter)
  };
  // The gait's stance forces at this step (docs/box2d.md, "Gait").
  struct Stance {
    double dv = 0;    // leg speed offset about u1_ref [m/s]
    double load = 1;  // normal load / (m g)
  };
  Stance stance(double h, double leg_speed);

  void build_world(const BodyState& start);
  void physics_step(const Command& u);
  // The random and scheduled disturbances at time t after a step of h: force and torque.
  void disturbance(double h, double t, Vec2& force, double& torque);
  // Each slab's friction on its support from what presses it: itself, the slabs on it and,
  // on slab `under`, the robot's load [kg].
  void press_slabs(int under, double robot_load);
  Frame capture();
  double friction_under(int slab) const;

  Box2dConfig cfg_;
  std::unique_ptr<b2World> world_;
  b2Body* ground_ = nullptr;
  b2Body* body_ = nullptr;
  b2Body* camera_ = nullptr;
  b2MouseJoint* hand_ = nullptr;
  const char* saturated_ = nullptr;                         // the limit the last step hit
  std::int64_t ticks_ = 0;                                  // advance() calls since the reset
  std::array<std::int64_t, kSaturationCount> sat_ticks_{};  // of them, saturated per kind
  int saturation_index() const;                             // 1 + saturated_'s kind, 0 none
  std::vector<Slab> slabs_;
  double m_body_ = 0, m_cam_ = 0, i_body_ = 0, i_cam_ = 0;

  std::int64_t steps_ = 0;
  DelayedFrames<Frame> frames_;  // captured, not yet delivered
  Frame current_;                // the newest delivered frame: what the controller sees

  double u1_ref_ = 0;        // the legs' fore-aft speed reference, integrates v1 (eq. 1)
  double alphadot_ref_ = 0;  // the pan loop's reference, integrates v3 (eq. 2)
  Vec2 ou_force_ = Vec2::Zero();
  double ou_torque_ = 0;
  PortableRng disturbance_rng_, noise_rng_;
  double gait_phase_ = 0;          // strides since the reset (tripod gait)
  std::vector<double> slab_load_;  // per slab: what presses it on its support / g [kg]

  // For the extras: the last step's contact and disturbance.
  double last_mu_ = 0, last_slip_ = 0;
  Vec2 last_disturbance_ = Vec2::Zero();
  double last_disturbance_torque_ = 0;
};

}  // namespace panservo
