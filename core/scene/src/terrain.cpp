// The terrain section: [terrain], [[terrain.patch]], [[terrain.slab]], [[obstacle]].
#include "panservo/scene/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "document.hpp"
#include "panservo/scene/section.hpp"

namespace panservo {

namespace {

using P = Param<Terrain>;

const P kTerrain[] = {
    {{.key = "terrain.default_friction",
      .def = 0.8,
      .range = {0.0, 10.0},
      .label = "ground friction mu",
      .help = "mu where no patch or slab lies (0.8: good traction)",
      .flags = kLive,
      .slider = {0.02, 1.5, true}},
     PANSERVO_FIELD(default_friction)},
    {{.key = "terrain.slab_friction_scale",
      .def = 1.0,
      .range = {0.0, 1e3},
      .label = "slab friction scale",
      .help = "multiplies every slab's `ground_friction`: how loose the sheets are (a sweep's "
              "axis; Fig. 4's looseness)"},
     PANSERVO_FIELD(slab_friction_scale)},
    {{.key = "terrain.slab_jitter",
      .def = 0.0,
      .range = {0.0, 10.0},
      .unit = "m",
      .label = "slab placement jitter",
      .help = "each slab starts moved by up to this along each axis, drawn from `sim.seed` "
              "(a stack moves with its bottom sheet)"},
     PANSERVO_FIELD(slab_jitter)},
    {{.key = "terrain.patch",
      .type = ParamType::table_array,
      .label = "ground patches",
      .help = "regions of different ground; later patches lie on top"}},
    {{.key = "terrain.patch[].polygon",
      .type = ParamType::polygon,
      .unit = "m",
      .help = "a region of different ground",
      .flags = kRequired}},
    {{.key = "terrain.patch[].friction",
      .def = 0.8,
      .range = {0.0, 10.0},
      .help = "its mu (slippery plastic: about 0.1)"}},
    {{.key = "terrain.slab",
      .type = ParamType::table_array,
      .label = "loose slabs",
      .help = "loose sheets on the ground, bodies of their own the robot can push"}},
    {{.key = "terrain.slab[].polygon",
      .type = ParamType::polygon,
      .unit = "m",
      .help = "where the slab lies at t = 0",
      .flags = kRequired}},
    {{.key = "terrain.slab[].friction",
      .def = 0.8,
      .range = {0.0, 10.0},
      .help = "mu between the robot's feet and the slab"}},
    {{.key = "terrain.slab[].ground_friction",
      .def = 0.1,
      .range = {0.0, 10.0},
      .help = "mu between the slab and what it lies on (the ground, or the slab `on` names)"}},
    {{.key = "terrain.slab[].on",
      .type = ParamType::integer,
      .def = -1,
      .range = {-1.0, 1e6},
      .help = "index of an earlier slab this one lies on (sheets in layers; it must overlap "
              "it); -1: the ground"}},
    {{.key = "terrain.slab[].mass",
      .def = 2.0,
      .range = {0.0, 1e4, true},
      .unit = "kg",
      .help = "its mass"}},
    {{.key = "obstacle",
      .type = ParamType::table_array,
      .label = "obstacles",
      .help = "static obstacles the robot's body hits"}},
    {{.key = "obstacle[].polygon",
      .type = ParamType::polygon,
      .unit = "m",
      .help = "a static obstacle",
      .flags = kRequired}},
};

const ParamInfo& info(std::string_view key) {
  return entry(terrain_params(), key).info;
}

// Shortest edge and smallest area a polygon may have; below these it is degenerate.
constexpr double kMinEdge = 1e-3;  // [m]
constexpr double kMinArea = 1e-6;  // [m^2]

double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}

// Two convex counter-clockwise polygons share interior points: no edge of either separates them.
bool convex_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  const auto separates = [](const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 e = p[(i + 1) % p.size()] - p[i];
      bool all_outside = true;
      for (const Vec2& v : q)
        if (cross(e, v - p[i]) > 1e-12) all_outside = false;
      if (all_outside) return true;
    }
    return false;
  };
  return !separates(a, b) && !separates(b, a);
}

std::string indexed(std::string_view base, std::size_t i, std::string_view field) {
  return std::string(base) + "[" + std::to_string(i) + "]." + std::string(field);
}

// A friction coefficient of an array entry: its own message, as the terrain's readers say it.
double friction(const SceneReader& r, const std::string& key, const ParamInfo& p) {
  if (!r.has(key)) return p.def;
  const double mu = r.number(key, ParamInfo{.key = p.key, .def = p.def});
  if (mu < 0) r.fail(key, "friction must be >= 0");
  if (const std::string why = p.check(mu); !why.empty()) r.fail(key, why);
  return mu;
}

void read_terrain(const SceneReader& r, Terrain& t) {
  for (std::size_t i = 0; i < r.count("terrain.patch"); ++i) {
    TerrainPatch p;
    p.polygon = r.polygon(indexed("terrain.patch", i, "polygon"));
    p.friction =
        friction(r, indexed("terrain.patch", i, "friction"), info("terrain.patch[].friction"));
    t.patches.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < r.count("terrain.slab"); ++i) {
    TerrainSlab b;
    b.polygon = r.polygon(indexed("terrain.slab", i, "polygon"));
    b.friction =
        friction(r, indexed("terrain.slab", i, "friction"), info("terrain.slab[].friction"));
    b.ground_friction = friction(r, indexed("terrain.slab", i, "ground_friction"),
                                 info("terrain.slab[].ground_friction"));
    const std::string mk = indexed("terrain.slab", i, "mass");
    if (r.has(mk)) {
      b.mass = r.number(mk, ParamInfo{.key = "terrain.slab[].mass", .def = b.mass});
      if (b.mass <= 0) r.fail(mk, "mass must be positive [kg]");
      if (const std::string why = info("terrain.slab[].mass").check(b.mass); !why.empty())
        r.fail(mk, why);
    }
    const std::string ok = indexed("terrain.slab", i, "on");
    if (r.has(ok)) {
      const double on = r.number(ok, info("terrain.slab[].on"));
      if (on != std::floor(on) || on < -1 || on >= static_cast<double>(i))
        r.fail(ok, "must be -1 (the ground) or the index of an earlier slab (0.." +
                       std::to_string(static_cast<long long>(i) - 1) + ")");
      b.on = static_cast<int>(on);
      if (b.on >= 0 && !convex_overlap(b.polygon, t.slabs[static_cast<std::size_t>(b.on)].polygon))
        r.fail(ok, "slab " + std::to_string(i) + " does not overlap slab " + std::to_string(b.on) +
                       ", its support");
    }
    t.slabs.push_back(std::move(b));
  }
  for (std::size_t i = 0; i < r.count("obstacle"); ++i)
    t.obstacles.push_back({r.polygon(indexed("obstacle", i, "polygon"))});
}

Terrain& terrain_slot(Scene& s) {
  return s.terrain;
}

}  // namespace

std::span<const Param<Terrain>> terrain_params() {
  return kTerrain;
}

const SectionSpec<Terrain>& terrain_section() {
  static const SectionSpec<Terrain> spec{"terrain", "Terrain (the Box2D back-end and the views)",
                                         kTerrain, &read_terrain, &terrain_slot};
  return spec;
}

// Reads a convex polygon [[x, y], ...] at `key`; either winding, stored counter-clockwise.
std::vector<Vec2> SceneReader::polygon(std::string_view key) const {
  const toml::node* n = find_node(scene_, key);
  if (!n) fail(key, "missing required key (an array of [x, y] vertices)");
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of [x, y] vertices");
  std::vector<Vec2> v;
  for (const toml::node& e : *a) {
    const toml::array* p = e.as_array();
    if (!p || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
      fail_at(scene_, key, &e, "each vertex must be an array of 2 numbers [x, y]");
    const Vec2 q((*p)[0].value_or(0.0), (*p)[1].value_or(0.0));
    if (!q.allFinite()) fail_at(scene_, key, &e, "vertex coordinates must be finite");
    v.push_back(q);
  }
  const std::size_t m = v.size();
  if (m < 3) fail(key, "degenerate polygon: needs at least 3 vertices");
  for (std::size_t i = 0; i < m; ++i)
    if ((v[(i + 1) % m] - v[i]).norm() < kMinEdge)
      fail(key, "degenerate polygon: vertices " + std::to_string(i) + " and " +
                    std::to_string((i + 1) % m) + " are closer than 1 mm");
  double area2 = 0;  // twice the signed area (shoelace)
  for (std::size_t i = 0; i < m; ++i) area2 += cross(v[i], v[(i + 1) % m]);
  if (std::abs(area2) / 2 < kMinArea)
    fail(key, "degenerate polygon: zero area (collinear vertices)");
  const double sign = area2 > 0 ? 1.0 : -1.0;
  // Convex and simple: every turn strictly the same way as the winding, and the turns add up
  // to one full revolution (a star polygon turns the same way but winds twice).
  double turning = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 e0 = v[(i + 1) % m] - v[i], e1 = v[(i + 2) % m] - v[(i + 1) % m];
    const double c = cross(e0, e1);
    if (sign * c <= 1e-9 * e0.norm() * e1.norm()) {
      const bool straight = std::abs(c) <= 1e-9 * e0.norm() * e1.norm();
      std::ostringstream os;
      os << (straight ? "degenerate polygon: a straight angle"
                      : "not convex: the polygon turns back")
         << " at vertex " << (i + 1) % m << " (" << v[(i + 1) % m][0] << ", " << v[(i + 1) % m][1]
         << ")";
      fail(key, os.str());
    }
    turning += std::atan2(c, e0.dot(e1));
  }
  if (std::abs(std::abs(turning) - 2 * kPi) > 1e-6)
    fail(key, "not convex: the polygon crosses itself");
  if (sign < 0) std::reverse(v.begin(), v.end());
  return v;
}

Vec2 polygon_centroid(const std::vector<Vec2>& poly) {
  double a = 0;
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    const double cr = p.x() * q.y() - q.x() * p.y();
    a += cr;
    c += (p + q) * cr;
  }
  if (std::abs(a) < 1e-12) {
    Vec2 m = Vec2::Zero();
    for (const Vec2& p : poly) m += p;
    return poly.empty() ? m : Vec2(m / static_cast<double>(poly.size()));
  }
  return c / (3 * a);
}

Vec2 body_to_world(const Vec3& q, const Vec2& p) {
  const double ca = std::cos(q[2]), sa = std::sin(q[2]);
  return {q[0] + ca * p.x() - sa * p.y(), q[1] + sa * p.x() + ca * p.y()};
}

double slab_moved(const TerrainSlab& slab, const Vec3& start, const Vec3& now) {
  const Vec2 c = polygon_centroid(slab.polygon);
  return (body_to_world(now, c) - body_to_world(start, c)).norm();
}

}  // namespace panservo
