// The seam between the controller and a robot: anything that takes commands and gives
// measurements (the ideal plant here; Box2D, the serial robot and a replay in plugins/).
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "panservo/core/types.hpp"

namespace panservo {

// Gives the command for a measurement; back-ends that integrate the controller inside their
// step (the ideal plant's RK4 stages) call it. It must not change the controller's state.
class CommandSource {
 public:
  virtual Command command(const Measurement& m) = 0;

 protected:
  ~CommandSource() = default;
};

class Timeline;
class LiveLink;
class Camera;

// The capabilities a back-end has (capabilities.hpp); null where it has none.
struct Capabilities {
  Timeline* timeline = nullptr;   // a recording that can be scrubbed (replay)
  LiveLink* live_link = nullptr;  // a real robot behind a link (serial)
  Camera* camera = nullptr;       // a camera in the loop (vision)
};

// How large a command the robot can follow, in the commands' units: beyond these the motors
// or the feet's traction saturate. NaN: no such limit.
struct CommandLimits {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double v1 = kNone;  // |v1| [m/s^2], fore-aft acceleration (eq. 1)
  double v3 = kNone;  // |v3| [rad/s^2], pan acceleration (eq. 2)
  double u2_rate =
      kNone;  // |du2/dt| [rad/s^2]: u2 is followed within a step, its change is bounded
};

class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  virtual const char* name() const = 0;
  // The measurement at the back-end's current time.
  virtual Measurement measure() = 0;
  // Applies u (held for dt, or re-evaluated through `stages` where the back-end integrates
  // the closed loop itself) and advances time by dt.
  virtual void advance(double dt, const Command& u, CommandSource* stages) = 0;
  // Best known state: exact for simulations, an estimate for a real robot.
  virtual BodyState state() const = 0;
  virtual double time() const = 0;
  // Restarts at t = 0 from `start`.
  virtual void reset(const BodyState& start) = 0;
  // The run is over: what the back-end wrote (a recording) is closed and checked; throws
  // std::runtime_error naming it when it was not written whole.
  virtual void finish() {}

  // Extra trace columns this back-end adds (slip, slab positions, link statistics).
  virtual int extra_count() const { return 0; }
  virtual const char* extra_name(int /*i*/) const { return ""; }
  virtual void extras(double* /*out*/) const {}

  // Poses (x, y, angle) of the world's moving bodies other than the robot, e.g. the loose
  // slabs of a Box2D scene in the order the scene lists them; for the views. A pose maps the
  // body's outline as the scene gives it to where it is now: w -> R(angle) w + (x, y).
  // movable_start is the pose at t = 0: (0, 0, 0) unless the body was placed at random.
  virtual int movable_count() const { return 0; }
  virtual Vec3 movable_pose(int /*i*/) const { return Vec3::Zero(); }
  virtual Vec3 movable_start(int /*i*/) const { return Vec3::Zero(); }
  // True when sim.seed changes the run (noise, random disturbances, random placement); false
  // when runs differing only in their seed are one run repeated.
  virtual bool seeded() const { return false; }

  // A hand on the robot: while `target` is set the back-end pulls the body towards that world
  // point (a shove from the GUI; Box2D uses a mouse joint); null lets go. Returns false when
  // the back-end cannot be pushed (a real robot).
  virtual bool drag_to(const Vec2* /*target*/) { return false; }
  // The name of a limit the last step's command hit ("traction", "drive force", "pan torque",
  // ...), or null when none did.
  virtual const char* saturated() const { return nullptr; }
  // Every name saturated() can return, in a fixed order (a sweep's columns).
  virtual std::span<const char* const> saturation_kinds() const { return {}; }
  // The limits now in the commands' own units (eq. 1-2; docs/box2d.md, "Limits"); NaN where
  // the back-end has none (the ideal plant).
  virtual CommandLimits command_limits() const { return {}; }

  // Live parameters (the parameter table's kLive entries of the back-end's scene section, by
  // key): the value now, or nullopt when the back-end does not take `key`. set_param returns
  // false when it refused (not taken, or outside the table's range).
  virtual std::optional<double> param(std::string_view /*key*/) const { return std::nullopt; }
  virtual bool set_param(std::string_view /*key*/, double /*value*/) { return false; }

  // What the back-end offers beyond stepping (capabilities.hpp); a decorator adds its own to
  // its inner back-end's.
  virtual Capabilities capabilities() { return {}; }

  // Shorthands for capabilities(): null when the back-end has none.
  Timeline* timeline() { return capabilities().timeline; }
  LiveLink* live_link() { return capabilities().live_link; }
  Camera* camera() { return capabilities().camera; }
};

}  // namespace panservo
