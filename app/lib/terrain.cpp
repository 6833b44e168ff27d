#include "panservo/app/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "panservo/app/scene.hpp"

namespace panservo {

namespace {

// The terrain's keys belong with their reader, so any front end that reads terrain accepts them.
const bool kTerrainKeys = [] {
  register_scene_keys({
      {"terrain.default_friction", KeyType::number},
      {"terrain.patch", KeyType::table_array},
      {"terrain.patch[].polygon", KeyType::array},
      {"terrain.patch[].friction", KeyType::number},
      {"terrain.slab", KeyType::table_array},
      {"terrain.slab[].polygon", KeyType::array},
      {"terrain.slab[].friction", KeyType::number},
      {"terrain.slab[].ground_friction", KeyType::number},
      {"terrain.slab[].mass", KeyType::number},
      {"obstacle", KeyType::table_array},
      {"obstacle[].polygon", KeyType::array},
  });
  return true;
}();

// Shortest edge and smallest area a polygon may have; below these it is degenerate.
constexpr double kMinEdge = 1e-3;  // [m]
constexpr double kMinArea = 1e-6;  // [m^2]

double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}

std::string indexed(std::string_view base, std::size_t i, std::string_view field) {
  return std::string(base) + "[" + std::to_string(i) + "]." + std::string(field);
}

// Reads a convex polygon [[x, y], ...] at `key`; either winding, stored counter-clockwise.
std::vector<Vec2> polygon(const Scene& s, const std::string& key) {
  const toml::node* n = s.find(key);
  if (!n) s.fail(key, nullptr, "missing required key (an array of [x, y] vertices)");
  const toml::array* a = n->as_array();
  if (!a) s.fail(key, n, "expected an array of [x, y] vertices");
  std::vector<Vec2> v;
  for (const toml::node& e : *a) {
    const toml::array* p = e.as_array();
    if (!p || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
      s.fail(key, &e, "each vertex must be an array of 2 numbers [x, y]");
    const Vec2 q((*p)[0].value_or(0.0), (*p)[1].value_or(0.0));
    if (!q.allFinite()) s.fail(key, &e, "vertex coordinates must be finite");
    v.push_back(q);
  }
  const std::size_t m = v.size();
  if (m < 3) s.fail(key, n, "degenerate polygon: needs at least 3 vertices");
  for (std::size_t i = 0; i < m; ++i)
    if ((v[(i + 1) % m] - v[i]).norm() < kMinEdge)
      s.fail(key, n,
             "degenerate polygon: vertices " + std::to_string(i) + " and " +
                 std::to_string((i + 1) % m) + " are closer than 1 mm");
  double area2 = 0;  // twice the signed area (shoelace)
  for (std::size_t i = 0; i < m; ++i) area2 += cross(v[i], v[(i + 1) % m]);
  if (std::abs(area2) / 2 < kMinArea)
    s.fail(key, n, "degenerate polygon: zero area (collinear vertices)");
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
      s.fail(key, n, os.str());
    }
    turning += std::atan2(c, e0.dot(e1));
  }
  if (std::abs(std::abs(turning) - 2 * kPi) > 1e-6)
    s.fail(key, n, "not convex: the polygon crosses itself");
  if (sign < 0) std::reverse(v.begin(), v.end());
  return v;
}

double friction(const Scene& s, const std::string& key, double def) {
  const toml::node* n = s.find(key);
  if (!n) return def;
  const double mu = n->value_or(0.0);
  if (!std::isfinite(mu)) s.fail(key, n, "must be finite");
  if (mu < 0) s.fail(key, n, "friction must be >= 0");
  return mu;
}

const toml::array* table_array(const Scene& s, std::string_view key) {
  const toml::node* n = s.find(key);
  return n ? n->as_array() : nullptr;
}

}  // namespace

Terrain read_terrain(const Scene& s) {
  (void)kTerrainKeys;
  Terrain t;
  t.default_friction = friction(s, "terrain.default_friction", t.default_friction);
  if (const toml::array* a = table_array(s, "terrain.patch"))
    for (std::size_t i = 0; i < a->size(); ++i) {
      TerrainPatch p;
      p.polygon = polygon(s, indexed("terrain.patch", i, "polygon"));
      p.friction = friction(s, indexed("terrain.patch", i, "friction"), p.friction);
      t.patches.push_back(std::move(p));
    }
  if (const toml::array* a = table_array(s, "terrain.slab"))
    for (std::size_t i = 0; i < a->size(); ++i) {
      TerrainSlab b;
      b.polygon = polygon(s, indexed("terrain.slab", i, "polygon"));
      b.friction = friction(s, indexed("terrain.slab", i, "friction"), b.friction);
      b.ground_friction =
          friction(s, indexed("terrain.slab", i, "ground_friction"), b.ground_friction);
      const std::string mk = indexed("terrain.slab", i, "mass");
      if (const toml::node* m = s.find(mk)) {
        b.mass = m->value_or(0.0);
        if (!std::isfinite(b.mass)) s.fail(mk, m, "must be finite");
        if (b.mass <= 0) s.fail(mk, m, "mass must be positive [kg]");
      }
      t.slabs.push_back(std::move(b));
    }
  if (const toml::array* a = table_array(s, "obstacle"))
    for (std::size_t i = 0; i < a->size(); ++i)
      t.obstacles.push_back({polygon(s, indexed("obstacle", i, "polygon"))});
  return t;
}

}  // namespace panservo
