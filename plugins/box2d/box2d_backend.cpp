#include "box2d_backend.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace panservo {

namespace {

// Collision categories: the robot's body and the slabs hit obstacles; the camera, the slabs
// among themselves and the robot against the slabs it stands on do not collide.
constexpr std::uint16_t kCatRobot = 0x1, kCatObstacle = 0x2, kCatSlab = 0x4;
constexpr int kVelocityIterations = 8, kPositionIterations = 3;

b2Vec2 b2(const Vec2& v) {
  return {static_cast<float>(v[0]), static_cast<float>(v[1])};
}
Vec2 vec(const b2Vec2& v) {
  return {v.x, v.y};
}
double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}

bool inside_convex(const std::vector<Vec2>& ccw, const Vec2& p) {
  for (std::size_t i = 0; i < ccw.size(); ++i)
    if (cross(ccw[(i + 1) % ccw.size()] - ccw[i], p - ccw[i]) < 0) return false;
  return true;
}

double area(const std::vector<Vec2>& ccw) {
  double a2 = 0;
  for (std::size_t i = 0; i < ccw.size(); ++i) a2 += cross(ccw[i], ccw[(i + 1) % ccw.size()]);
  return a2 / 2;
}

// Adds a convex polygon as fixtures of at most b2_maxPolygonVertices vertices each (a fan of
// convex pieces sharing vertex 0).
void add_polygon(b2Body* body, const std::vector<Vec2>& ccw, b2FixtureDef fd) {
  const std::size_t n = ccw.size(), step = b2_maxPolygonVertices - 2;
  for (std::size_t first = 1; first + 1 < n; first += step) {
    b2Vec2 pts[b2_maxPolygonVertices];
    int k = 0;
    pts[k++] = b2(ccw[0]);
    for (std::size_t i = first; i < n && k < b2_maxPolygonVertices; ++i) pts[k++] = b2(ccw[i]);
    b2PolygonShape shape;
    shape.Set(pts, k);
    fd.shape = &shape;
    body->CreateFixture(&fd);
    if (first + step + 1 >= n) break;
  }
}

double clamp_abs(double x, double limit) {
  return std::clamp(x, -limit, limit);
}

// The trace columns this back-end adds (docs/box2d.md, "Trace columns").
constexpr const char* kExtraNames[] = {
    "v_lat",   // body's lateral speed over the world [m/s]
    "slip",    // lateral speed relative to the surface under the feet [m/s]
    "mu",      // friction coefficient under the robot's centre
    "slab",    // index of the slab under it, -1 for none
    "slab_x",  // that slab's centre of mass in the world [m] (nan without a slab)
    "slab_y",
    "dist_fx",  // disturbance force on the body, world frame [N]
    "dist_fy",
    "dist_tau",  // disturbance torque [N m]
    "sat",       // the limit the tick's command hit: 1 + its index in kSaturationKinds, 0 none
    // Share of the run's ticks so far on which the command hit each limit.
    "sat_drive_force",
    "sat_traction",
    "sat_pan_torque",
    "sat_yaw_traction",
    "sat_yaw_torque",
};
constexpr int kExtraCount = static_cast<int>(sizeof(kExtraNames) / sizeof(kExtraNames[0]));
static_assert(kExtraCount == 10 + Box2dBackend::kSaturationCount);
static_assert(std::size(Box2dBackend::kSaturationKinds) == Box2dBackend::kSaturationCount);

}  // namespace

Box2dBackend::Box2dBackend(const Box2dConfig& cfg) : cfg_(cfg), frames_(cfg.camera.frames) {
  reset(cfg_.start);
}

Box2dBackend::~Box2dBackend() = default;

void Box2dBackend::build_world(const BodyState& start) {
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));  // top-down: no gravity
  world_->SetAllowSleeping(false);
  slabs_.clear();

  b2BodyDef gd;
  b2Body* ground = world_->CreateBody(&gd);
  ground_ = ground;
  hand_ = nullptr;
  for (const Obstacle& o : cfg_.terrain.obstacles) {
    b2FixtureDef fd;
    fd.filter.categoryBits = kCatObstacle;
    fd.filter.maskBits = kCatRobot | kCatSlab;
    add_polygon(ground, o.polygon, fd);
  }

  // Slabs: bodies whose frame is the world frame moved by their jitter at t = 0, held by
  // friction to what they lie on (the ground, or an earlier slab; a stack moves as one).
  PortableRng placement(cfg_.seed * 2 + 3);
  for (const TerrainSlab& s : cfg_.terrain.slabs) {
    Vec3 start = Vec3::Zero();
    if (s.on >= 0) {
      start = slabs_[static_cast<std::size_t>(s.on)].start;
    } else if (const double j = cfg_.terrain.slab_jitter; j > 0) {
      start[0] = j * (2 * placement.uniform() - 1);
      start[1] = j * (2 * placement.uniform() - 1);
    }
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position.Set(static_cast<float>(start[0]), static_cast<float>(start[1]));
    b2Body* b = world_->CreateBody(&bd);
    b2FixtureDef fd;
    fd.density = static_cast<float>(s.mass / area(s.polygon));
    fd.filter.categoryBits = kCatSlab;
    fd.filter.maskBits = kCatObstacle;
    add_polygon(b, s.polygon, fd);
    b2FrictionJointDef jd;
    jd.Initialize(s.on >= 0 ? slabs_[static_cast<std::size_t>(s.on)].body : ground, b,
                  b->GetWorldCenter());
    b2FrictionJoint* j = static_cast<b2FrictionJoint*>(world_->CreateJoint(&jd));
    Slab slab;
    slab.body = b;
    slab.ground = j;
    slab.on = s.on;
    slab.start = start;
    slab.mass = b->GetMass();
    slab.inertia = b->GetInertia();  // about the centre of mass
    slab.friction = s.friction;
    slab.ground_friction = s.ground_friction * cfg_.terrain.slab_friction_scale;
    // Ground friction's torque arm: a uniformly loaded disc of the same area turns against
    // 2/3 of its radius.
    slab.radius = 2.0 / 3.0 * std::sqrt(area(s.polygon) / kPi);
    slabs_.push_back(slab);
  }
  slab_load_.assign(slabs_.size(), 0.0);

  const RobotParams& r = cfg_.robot;
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position.Set(static_cast<float>(start.p1), static_cast<float>(start.p2));
  bd.angle = static_cast<float>(start.theta);
  bd.linearVelocity = b2(start.u1 * Vec2(std::cos(start.theta), std::sin(start.theta)));
  body_ = world_->CreateBody(&bd);
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(r.length / 2), static_cast<float>(r.width / 2));
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = static_cast<float>(r.mass / (r.length * r.width));
  fd.friction = 0.3f;  // against obstacles
  fd.filter.categoryBits = kCatRobot;
  fd.filter.maskBits = kCatObstacle;
  body_->CreateFixture(&fd);

  // The pan camera: its optical centre on the pan axis at the body origin (eq. 2).
  bd.angle = static_cast<float>(start.alpha);
  bd.angularVelocity = static_cast<float>(start.alphadot);
  camera_ = world_->CreateBody(&bd);
  b2CircleShape disc;
  disc.m_radius = static_cast<float>(r.camera_radius);
  b2FixtureDef cd;
  cd.shape = &disc;
  cd.density = static_cast<float>(r.camera_mass / (kPi * r.camera_radius * r.camera_radius));
  cd.filter.maskBits = 0;
  camera_->CreateFixture(&cd);
  b2RevoluteJointDef jd;
  jd.Initialize(body_, camera_, body_->GetPosition());
  world_->CreateJoint(&jd);

  m_body_ = body_->GetMass();
  i_body_ = body_->GetInertia();
  m_cam_ = camera_->GetMass();
  i_cam_ = camera_->GetInertia();
}

void Box2dBackend::reset(const BodyState& start) {
  build_world(start);
  steps_ = 0;
  ticks_ = 0;
  sat_ticks_.fill(0);
  saturated_ = nullptr;
  u1_ref_ = start.u1;
  alphadot_ref_ = start.alphadot;
  // Separate streams, so adding sensor noise leaves the disturbance sequence unchanged.
  disturbance_rng_.seed(cfg_.seed * 2 + 1);
  noise_rng_.seed(cfg_.seed * 2 + 2);
  // The tripods' phase at t = 0, from its own stream (the other streams stay as they were).
  gait_phase_ = 0;
  if (cfg_.robot.gait.kind == Gait::tripod) gait_phase_ = PortableRng(cfg_.seed * 2 + 4).uniform();
  // The random disturbance starts in its stationary distribution.
  ou_force_ = cfg_.random.force_std * Vec2(disturbance_rng_.normal(), disturbance_rng_.normal());
  ou_torque_ = cfg_.random.torque_std * disturbance_rng_.normal();
  last_mu_ = friction_under(slab_under_robot());
  last_slip_ = 0;
  last_disturbance_.setZero();
  last_disturbance_torque_ = 0;
  // The camera has been looking before t = 0: the first frame is there at once.
  current_ = capture();
  frames_.reset(1);
}

int Box2dBackend::slab_under_robot() const {
  const b2Vec2 p = body_->GetPosition();
  for (int i = static_cast<int>(slabs_.size()) - 1; i >= 0; --i) {  // the last lies on top
    if (inside_convex(cfg_.terrain.slabs[i].polygon, vec(slabs_[i].body->GetLocalPoint(p))))
      return i;
  }
  return -1;
}

double Box2dBackend::friction_under(int slab) const {
  if (slab >= 0) return slabs_[slab].friction;
  const Vec2 p = vec(body_->GetPosition());
  const auto& patches = cfg_.terrain.patches;
  for (auto it = patches.rbegin(); it != patches.rend(); ++it)  // later patches lie on top
    if (inside_convex(it->polygon, p)) return it->friction;
  return cfg_.terrain.default_friction;
}

// One physics step with the command held. The ground acts on the robot through a foot
// velocity loop relative to the surface underfoot: fore-aft it servoes the legs' speed
// reference u1_ref (which integrates v1, eq. 1), sideways it cancels the slip; the two
// forces share the traction limit mu m g (a friction circle, the drive served first). Yaw tracks u2
// with a torque limited by the motor and by traction; the pan motor tracks alphadot_ref
// (integrating v3, eq. 2) in world coordinates, so it cancels the body's rotation.
void Box2dBackend::physics_step(const Command& u) {
  const double h = 1.0 / cfg_.physics_hz;
  const double t = time();
  const RobotParams& r = cfg_.robot;
  const double m = m_body_ + m_cam_;
  const double normal = m * kGravity;

  const int si = slab_under_robot();
  Slab* slab = si >= 0 ? &slabs_[si] : nullptr;
  const double mu = friction_under(si);
  const b2Vec2 pb = body_->GetPosition();
  const Vec2 p = vec(pb);
  const double th = body_->GetAngle();
  const Vec2 e(std::cos(th), std::sin(th)), n(-std::sin(th), std::cos(th));

  Vec2 v_surf = Vec2::Zero();
  double w_surf = 0;
  double m_long = m, m_lat = m, i_yaw = i_body_;
  if (slab) {
    v_surf = vec(slab->body->GetLinearVelocityFromWorldPoint(pb));
    w_surf = slab->body->GetAngularVelocity();
    // Reduced masses: the force between feet and slab moves both (the slab's effective mass
    // at the contact point along direction d is 1 / (1/M + (r x d)^2 / I)).
    const Vec2 rc = p - vec(slab->body->GetWorldCenter());
    auto reduced = [&](const Vec2& d) {
      const double c = cross(rc, d);
      const double inv_slab = 1 / slab->mass + c * c / slab->inertia;
      return 1 / (1 / m + inv_slab);
    };
    m_long = reduced(e);
    m_lat = reduced(n);
    i_yaw = 1 / (1 / i_body_ + 1 / slab->inertia);
  }
  const Vec2 v_rel = vec(body_->GetLinearVelocity()) - v_surf;
  const double vr_long = v_rel.dot(e), vr_lat = v_rel.dot(n);
  const double w_rel = body_->GetAngularVelocity() - w_surf;

  // Fore-aft: u1_ref' = v1 (eq. 1), or the brake's u1_ref' = -u1_ref / tau. The tripod gait
  // adds its stance forces as an oscillation of the legs' speed about u1_ref.
  u1_ref_ += h * (u.brake ? -u1_ref_ / r.brake_tau : u.v1);
  const Stance st = stance(h, std::abs(u1_ref_) + std::abs(w_rel) * r.yaw_lever);
  const double target = u1_ref_ + st.dv;
  const double f_drive = m_long * (target - vr_long) / h;
  double f_long = clamp_abs(f_drive, r.max_drive_force);
  saturated_ = std::abs(f_drive) > r.max_drive_force ? kSaturationKinds[0] : nullptr;
  // Traction: the drive takes what it needs up to mu N, the sideways grip gets the rest
  // of the friction circle (a foot that slips fore-aft holds nothing sideways).
  const double f_max = mu * normal * st.load;
  if (std::abs(f_long) > f_max) saturated_ = kSaturationKinds[1];
  f_long = clamp_abs(f_long, f_max);
  const double f_lat_max = std::sqrt(std::max(0.0, f_max * f_max - f_long * f_long));
  const double f_lat = clamp_abs(-m_lat * vr_lat / h, f_lat_max);
  // Anti-windup: the reference keeps what the force can realise.
  const double achieved = vr_long + f_long * h / m_long;
  if (std::abs(target - achieved) > 1e-12) u1_ref_ = achieved - st.dv;
  const Vec2 f = f_long * e + f_lat * n;

  // Pan: alphadot_ref' = v3 (eq. 2) in world coordinates, or the brake.
  alphadot_ref_ += h * (u.brake ? -alphadot_ref_ / r.brake_tau : u.v3);
  const double w_cam = camera_->GetAngularVelocity();
  double tau_pan = i_cam_ * (alphadot_ref_ - w_cam) / h;
  if (std::abs(tau_pan) > r.max_pan_torque) {
    saturated_ = kSaturationKinds[2];
    tau_pan = clamp_abs(tau_pan, r.max_pan_torque);
    alphadot_ref_ = w_cam + tau_pan * h / i_cam_;
  }

  // Yaw: thetadot = u2 (eq. 1; the safe command has u2 = 0) relative to the surface, with the
  // pan motor's reaction on the body cancelled.
  const double tau_limit = std::min(r.max_yaw_torque, mu * normal * st.load * r.yaw_lever);
  const double tau_need = i_yaw * (u.u2 - w_rel) / h + tau_pan;
  if (std::abs(tau_need) > tau_limit)
    saturated_ = tau_limit < r.max_yaw_torque ? kSaturationKinds[3] : kSaturationKinds[4];
  const double tau_yaw = clamp_abs(tau_need, tau_limit);

  Vec2 fd;
  double td = 0;
  disturbance(h, t, fd, td);

  // The ground's force is shared by body and camera in proportion to mass, so the pan joint
  // carries none of it.
  body_->ApplyForceToCenter(b2(f * (m_body_ / m) + fd), false);
  camera_->ApplyForceToCenter(b2(f * (m_cam_ / m)), false);
  body_->ApplyTorque(static_cast<float>(tau_yaw - tau_pan + td), false);
  camera_->ApplyTorque(static_cast<float>(tau_pan), false);
  press_slabs(si, m * st.load);
  if (slab) {
    slab->body->ApplyForce(b2(-f), pb, false);  // the feet push the slab back
    slab->body->ApplyTorque(static_cast<float>(-tau_yaw), false);
  }

  world_->Step(static_cast<float>(h), kVelocityIterations, kPositionIterations);
  ++steps_;

  last_mu_ = mu;
  last_slip_ = vr_lat;
  last_disturbance_ = fd;
  last_disturbance_torque_ = td;

  frames_.capture_due(time(), [this] { return capture(); });
  frames_.deliver_due(time(), [this](const Frame& f) { current_ = f; });
}

// Disturbances: Ornstein-Uhlenbeck force and torque, exact discretisation, plus pushes.
void Box2dBackend::disturbance(double h, double t, Vec2& force, double& torque) {
  const RandomDisturbance& rd = cfg_.random;
  if (rd.force_std > 0 || rd.torque_std > 0) {
    const double a = std::exp(-h / rd.tau), b = std::sqrt(1 - a * a);
    const double n1 = disturbance_rng_.normal(), n2 = disturbance_rng_.normal(),
                 n3 = disturbance_rng_.normal();
    ou_force_ = a * ou_force_ + b * rd.force_std * Vec2(n1, n2);
    ou_torque_ = a * ou_torque_ + b * rd.torque_std * n3;
  }
  force = ou_force_;
  torque = ou_torque_;
  for (const Push& push : cfg_.pushes)
    if (t >= push.t - 1e-12 && t < push.t + push.duration - 1e-12) {
      force += push.force;
      torque += push.torque;
    }
}

void Box2dBackend::press_slabs(int under, double robot_load) {
  for (std::size_t i = 0; i < slabs_.size(); ++i)
    slab_load_[i] = slabs_[i].mass + (static_cast<int>(i) == under ? robot_load : 0.0);
  for (std::size_t i = slabs_.size(); i-- > 0;)
    if (slabs_[i].on >= 0) slab_load_[static_cast<std::size_t>(slabs_[i].on)] += slab_load_[i];
  for (std::size_t i = 0; i < slabs_.size(); ++i) {
    Slab& s = slabs_[i];
    const double limit = s.ground_friction * slab_load_[i] * kGravity;
    s.ground->SetMaxForce(static_cast<float>(limit));
    s.ground->SetMaxTorque(static_cast<float>(limit * s.radius));
  }
}

// The tripod gait (docs/box2d.md, "Gait"): the legs stride at f = leg speed / stride_length,
// two stances (one per tripod) a stride. Over a stance of phase psi in [0, 2 pi) the feet
// push fore-aft with -A s m g sin(psi) (braking, then propulsive) under a normal load
// m g (1 - B s cos(psi)) (largest at mid-stance). s = min(1, (f / full_hz)^2): a gait of fixed
// surge amplitude, whose forces fade as the robot stops. As a speed about u1_ref the force is
// dv = A s g cos(psi) / omega, omega = 4 pi f.
Box2dBackend::Stance Box2dBackend::stance(double h, double leg_speed) {
  const GaitParams& g = cfg_.robot.gait;
  if (g.kind != Gait::tripod) return {};
  const double f = leg_speed / g.stride_length;
  gait_phase_ += h * f;
  gait_phase_ -= std::floor(gait_phase_);
  const double psi = 4 * kPi * gait_phase_;
  const double ratio = f / g.full_hz, s = std::min(1.0, ratio * ratio);
  // s / omega without dividing by a vanishing f: ratio / (4 pi full_hz) below full_hz.
  const double s_over_omega = ratio < 1 ? ratio / (4 * kPi * g.full_hz) : 1 / (4 * kPi * f);
  Stance st;
  st.dv = g.amplitude * kGravity * s_over_omega * std::cos(psi);
  st.load = 1 - g.load * s * std::cos(psi);
  return st;
}

Box2dBackend::Frame Box2dBackend::capture() {
  const Vec3 z(camera_->GetPosition().x, camera_->GetPosition().y, camera_->GetAngle());
  const Vec3 zdot(camera_->GetLinearVelocity().x, camera_->GetLinearVelocity().y,
                  camera_->GetAngularVelocity());
  Frame f;
  f.t = time();
  f.valid = in_visible_set(cfg_.sensor, z);  // field of view and the beacon's front
  f.y = c(cfg_.sensor, z);                   // eq. 15
  f.ydot = Dc(cfg_.sensor, z) * zdot;
  const CameraParams& cam = cfg_.camera;
  if (cam.noise > 0)
    for (int i = 0; i < 3; ++i) f.y[i] += cam.noise * noise_rng_.normal();
  if (cam.ydot_noise > 0)
    for (int i = 0; i < 3; ++i) f.ydot[i] += cam.ydot_noise * noise_rng_.normal();
  if (!f.y.allFinite() || !f.ydot.allFinite()) f.valid = false;
  return f;
}

Measurement Box2dBackend::measure() {
  // The heading gyro is read now, with its drift.
  return current_.measurement(body_->GetAngle() + cfg_.camera.gyro_drift * time());
}

void Box2dBackend::advance(double dt, const Command& u, CommandSource* /*stages*/) {
  const auto n = std::max<std::int64_t>(1, std::llround(dt * cfg_.physics_hz));
  Command held = u;
  // A non-finite command never reaches the motors: brake instead.
  if (!std::isfinite(held.v1) || !std::isfinite(held.v3) || !std::isfinite(held.u2))
    held = {0, 0, 0, true};
  if (held.brake) held.u2 = 0;
  for (std::int64_t i = 0; i < n; ++i) physics_step(held);
  // A tick saturates when its last step does (as RobotBackend::saturated() tells).
  ++ticks_;
  if (const int k = saturation_index(); k > 0) ++sat_ticks_[k - 1];
}

int Box2dBackend::saturation_index() const {
  for (int k = 0; k < kSaturationCount; ++k)
    if (saturated_ == kSaturationKinds[k]) return k + 1;
  return 0;
}

BodyState Box2dBackend::state() const {
  BodyState x;
  const b2Vec2 p = camera_->GetPosition();
  x.p1 = p.x;
  x.p2 = p.y;
  x.theta = body_->GetAngle();
  x.alpha = camera_->GetAngle();
  const double th = x.theta;
  x.u1 = vec(body_->GetLinearVelocity()).dot(Vec2(std::cos(th), std::sin(th)));
  x.alphadot = camera_->GetAngularVelocity();
  return x;
}

CommandLimits Box2dBackend::command_limits() const {
  const RobotParams& r = cfg_.robot;
  const double m = m_body_ + m_cam_, traction = friction_under(slab_under_robot()) * m * kGravity;
  CommandLimits l;
  l.v1 = std::min(r.max_drive_force, traction) / m;
  l.v3 = r.max_pan_torque / i_cam_;
  l.u2_rate = std::min(r.max_yaw_torque, traction * r.yaw_lever) / i_body_;
  return l;
}

int Box2dBackend::extra_count() const {
  return kExtraCount;
}

const char* Box2dBackend::extra_name(int i) const {
  return i >= 0 && i < kExtraCount ? kExtraNames[i] : "";
}

void Box2dBackend::extras(double* out) const {
  const double th = body_->GetAngle();
  const int si = slab_under_robot();
  const double na = std::numeric_limits<double>::quiet_NaN();
  out[0] = vec(body_->GetLinearVelocity()).dot(Vec2(-std::sin(th), std::cos(th)));
  out[1] = last_slip_;
  out[2] = last_mu_;
  out[3] = si;
  const Vec2 c = si >= 0 ? vec(slabs_[si].body->GetWorldCenter()) : Vec2(na, na);
  out[4] = c[0];
  out[5] = c[1];
  out[6] = last_disturbance_[0];
  out[7] = last_disturbance_[1];
  out[8] = last_disturbance_torque_;
  out[9] = saturation_index();
  for (int k = 0; k < kSaturationCount; ++k)
    out[10 + k] = ticks_ > 0 ? static_cast<double>(sat_ticks_[k]) / static_cast<double>(ticks_) : 0;
}

Vec3 Box2dBackend::movable_start(int i) const {
  return i >= 0 && i < movable_count() ? slabs_[static_cast<std::size_t>(i)].start : Vec3::Zero();
}

bool Box2dBackend::seeded() const {
  const RandomDisturbance& rd = cfg_.random;
  const CameraParams& c = cfg_.camera;
  return rd.force_std > 0 || rd.torque_std > 0 || c.noise > 0 || c.ydot_noise > 0 ||
         (cfg_.terrain.slab_jitter > 0 && !slabs_.empty()) || cfg_.robot.gait.kind == Gait::tripod;
}

Vec3 Box2dBackend::movable_pose(int i) const {
  if (i < 0 || i >= movable_count()) return Vec3::Zero();
  const b2Body* b = slabs_[i].body;
  return {b->GetPosition().x, b->GetPosition().y, b->GetAngle()};
}

bool Box2dBackend::drag_to(const Vec2* target) {
  if (!target) {
    if (hand_) world_->DestroyJoint(hand_);
    hand_ = nullptr;
    return true;
  }
  if (!hand_) {
    b2MouseJointDef md;
    md.bodyA = ground_;
    md.bodyB = body_;
    md.target = body_->GetPosition();
    md.maxForce = static_cast<float>(20.0 * (m_body_ + m_cam_) * kGravity);
    b2LinearStiffness(md.stiffness, md.damping, 3.0f, 0.7f, ground_, body_);
    hand_ = static_cast<b2MouseJoint*>(world_->CreateJoint(&md));
  }
  hand_->SetTarget(b2(*target));
  return true;
}

}  // namespace panservo
