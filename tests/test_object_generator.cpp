// The evaluation corpus's object generator: closed, outward meshes that match the analytic shapes
// they were built from, have the drawn dimensions, rest stably, and repeat with the seed; the
// tuning / validation split.
#include <trigrasp/eval/mesh_judge.hpp>
#include <trigrasp/eval/object_generator.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <utility>

using namespace trigrasp;
using eval::ObjectFamily;

namespace {

// Every directed edge once, its reverse once: closed, and every triangle wound like its neighbours.
bool closed_and_consistent(const io::TriangleMesh& m) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    const auto reverse = edges.find({e.second, e.first});
    if (reverse == edges.end() || reverse->second != 1) return false;
  }
  return true;
}

// The signed volume of each connected part: all positive when every closed part faces outward.
std::vector<double> part_volumes(const io::TriangleMesh& m) {
  std::vector<int> parent(m.vertices.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  for (const auto& t : m.triangles) {
    parent[static_cast<std::size_t>(root(t[1]))] = root(t[0]);
    parent[static_cast<std::size_t>(root(t[2]))] = root(t[0]);
  }
  std::map<int, double> volume;
  for (const auto& t : m.triangles) {
    volume[root(t[0])] += m.vertices[static_cast<std::size_t>(t[0])].dot(m.vertices[static_cast<std::size_t>(t[1])].cross(m.vertices[static_cast<std::size_t>(t[2])])) / 6.0;
  }
  std::vector<double> out;
  for (const auto& [r, v] : volume) out.push_back(v);
  return out;
}

// Of `samples` triangles (every k-th), the fraction whose centroid moved `step` along the
// triangle's own winding normal is outside, and moved against it inside.
double outward_fraction(const io::TriangleMesh& m, const eval::MeshDistance& d, double step, int samples = 200) {
  int ok = 0, n = 0;
  const std::size_t every = std::max<std::size_t>(1, m.triangles.size() / static_cast<std::size_t>(samples));
  for (std::size_t i = 0; i < m.triangles.size(); i += every) {
    const auto& t = m.triangles[i];
    const Eigen::Vector3d a = m.vertices[static_cast<std::size_t>(t[0])], b = m.vertices[static_cast<std::size_t>(t[1])],
                          c = m.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    if (cross.norm() < 1e-10) continue;
    const Eigen::Vector3d centroid = (a + b + c) / 3.0, normal = cross.normalized();
    ++n;
    ok += !d.inside(centroid + step * normal) && d.inside(centroid - step * normal);
  }
  return n ? static_cast<double>(ok) / n : 0.0;
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  }
  return in;
}

double distance_to_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d e = poly[i] - poly[j];
    const double s = std::clamp((p - poly[j]).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (poly[j] + s * e - p).norm());
  }
  return best;
}

}  // namespace

TEST_CASE("object generator: every family's meshes are closed, outward, drawn to size, at rest, and repeat with the seed") {
  for (const ObjectFamily family : eval::kObjectFamilies) {
    for (const std::uint64_t seed : {0ULL, 1ULL, 2ULL, 3ULL, 4ULL, 5ULL, 1'000'000ULL, 1'000'001ULL}) {
      const eval::GeneratedObject o = eval::generate_object(family, seed);
      CAPTURE(o.name);
      CAPTURE(o.description);
      CHECK(o.name == std::string(eval::to_string(family)) + "-" + std::to_string(seed));
      CHECK(closed_and_consistent(o.mesh));
      for (const double v : part_volumes(o.mesh)) CHECK(v > 0.0);
      // Probes just off the surface: outside along each triangle's normal, inside against it
      // (except where two parts touch or overlap, as a cap on its bottle: faces between parts).
      const eval::MeshDistance d(o.mesh.vertices, o.mesh.triangles);
      const bool parts_touch = family == ObjectFamily::compound || (family == ObjectFamily::cup && o.description.find("handle") != std::string::npos);
      if (!parts_touch) CHECK(outward_fraction(o.mesh, d, 2e-4) > 0.97);

      // The drawn extents, in the design frame.
      Eigen::AlignedBox3d box;
      for (const auto& v : o.mesh.vertices) box.extend(o.rest.inverse() * v);
      CHECK((box.sizes() - o.dimensions).cwiseAbs().maxCoeff() < 1e-6);

      // At rest: on z = 0, the centre of mass over the polygon of the points touching the table.
      double lowest = std::numeric_limits<double>::infinity();
      for (const auto& v : o.mesh.vertices) lowest = std::min(lowest, v.z());
      CHECK(std::abs(lowest) < 1e-9);
      std::vector<Eigen::Vector2d> touching;
      for (const auto& v : o.mesh.vertices) {
        if (v.z() < 1e-6) touching.emplace_back(v.x(), v.y());
      }
      const auto support = trigrasp::detail::convex_hull_2d(touching);
      REQUIRE(support.size() >= 3);
      const Eigen::Vector3d com = eval::centre_of_mass(o.mesh);
      CHECK(inside_polygon(support, com.head<2>()));
      CHECK(distance_to_polygon(support, com.head<2>()) > 1e-5);

      // On the table in front of the robot.
      Eigen::AlignedBox3d placed;
      for (const auto& v : o.mesh.vertices) placed.extend(o.mesh_to_root * v);
      CHECK(placed.min().z() == doctest::Approx(o.table_height).epsilon(1e-9));
      CHECK(placed.center().x() < -0.15);

      // The same seed, the same mesh.
      const eval::GeneratedObject again = eval::generate_object(family, seed);
      REQUIRE(again.mesh.vertices.size() == o.mesh.vertices.size());
      bool same = again.mesh.triangles == o.mesh.triangles;
      for (std::size_t i = 0; i < o.mesh.vertices.size(); ++i) same = same && again.mesh.vertices[i] == o.mesh.vertices[i];
      CHECK(same);
    }
  }
}

TEST_CASE("object generator: superquadrics against their inside-outside function") {
  Rng rng(7);
  for (int k = 0; k < 6; ++k) {
    const double a = rng.uniform(0.02, 0.05), b = rng.uniform(0.02, 0.05), c = rng.uniform(0.02, 0.06);
    const double e1 = rng.uniform(0.1, 2.0), e2 = rng.uniform(0.1, 2.0);
    CAPTURE(e1);
    CAPTURE(e2);
    const io::TriangleMesh m = eval::detail::superquadric(a, b, c, e1, e2);
    const eval::MeshDistance d(m.vertices, m.triangles);
    // F(s x) = s^(2/e1) F(x): the point at scale s of the surface point along a direction.
    auto F = [&](const Eigen::Vector3d& p) {
      return std::pow(std::pow(std::abs(p.x() / a), 2.0 / e2) + std::pow(std::abs(p.y() / b), 2.0 / e2), e2 / e1) +
             std::pow(std::abs(p.z() / c), 2.0 / e1);
    };
    int agree = 0, n = 0;
    for (int i = 0; i < 300; ++i) {
      const Eigen::Vector3d u = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
      const Eigen::Vector3d on = u * std::pow(F(u), -0.5 * e1);
      for (const double s : {0.75, 1.15}) {
        ++n;
        agree += d.inside(s * on) == (s < 1.0);
      }
    }
    CHECK(agree == n);
  }
}

TEST_CASE("object generator: revolutions and extrusions against their profiles and outlines") {
  Rng rng(11);
  // A bottle-like profile (poles on the axis) and a ring (a closed profile off the axis).
  const std::vector<Eigen::Vector2d> bottle = {{0.0, 0.0}, {0.03, 0.0}, {0.03, 0.1}, {0.012, 0.13}, {0.012, 0.15}, {0.0, 0.15}};
  const std::vector<Eigen::Vector2d> ring = {{0.02, 0.0}, {0.035, 0.0}, {0.035, 0.02}, {0.02, 0.02}};
  for (const auto& [profile, closed] : {std::pair{bottle, false}, std::pair{ring, true}}) {
    const io::TriangleMesh m = eval::detail::revolve(profile, 64, closed);
    CHECK(closed_and_consistent(m));
    const eval::MeshDistance d(m.vertices, m.triangles);
    std::vector<Eigen::Vector2d> region = profile;  // the profile closed along the axis
    int checked = 0;
    for (int i = 0; i < 2000 && checked < 300; ++i) {
      const Eigen::Vector3d p(rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), rng.uniform(-0.01, 0.16));
      const Eigen::Vector2d rz(std::hypot(p.x(), p.y()), p.z());
      if (distance_to_polygon(region, rz) < 1e-3) continue;  // within the chords' sag of the surface
      ++checked;
      CHECK(d.inside(p) == inside_polygon(region, rz));
    }
    CHECK(checked == 300);
  }
  // A cylinder's signed distance, against the analytic one, off its rims.
  const io::TriangleMesh cylinder = eval::detail::revolve({{0.0, 0.0}, {0.03, 0.0}, {0.03, 0.1}, {0.0, 0.1}}, 64);
  const eval::MeshDistance dc(cylinder.vertices, cylinder.triangles);
  for (int i = 0; i < 100; ++i) {
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi), r = rng.uniform(0.02, 0.04), z = rng.uniform(0.03, 0.07);
    const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), z);
    const double analytic = r - 0.03;
    CHECK(std::abs(dc.signed_distance(p) - analytic) < 1e-4);  // the 64-gon's chords sag 0.04 mm
  }
}

TEST_CASE("object generator: extrusions of concave outlines against point-in-polygon") {
  Rng rng(5);
  for (int k = 0; k < 10; ++k) {
    const char* kind = "";
    const std::vector<Eigen::Vector2d> outline = eval::detail::random_outline(rng, 0.08, 0.06, kind);
    CAPTURE(kind);
    const double t = 0.03;
    const io::TriangleMesh m = eval::detail::extrude(outline, t);
    CHECK(closed_and_consistent(m));
    CHECK(m.signed_volume() > 0.0);
    const eval::MeshDistance d(m.vertices, m.triangles);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p(rng.uniform(-0.06, 0.06), rng.uniform(-0.05, 0.05), rng.uniform(-0.005, 0.035));
      const bool truth = inside_polygon(outline, p.head<2>()) && p.z() > 0.0 && p.z() < t;
      CHECK(d.inside(p) == truth);
    }
  }
}

TEST_CASE("object generator: the judge's inside test counts overlapping closed parts as inside") {
  // A box through a cylinder's wall, as a mug's handle ends in the wall: ray parity would call
  // the overlap outside.
  io::TriangleMesh m = eval::detail::revolve({{0.0, 0.0}, {0.03, 0.0}, {0.03, 0.1}, {0.0, 0.1}}, 64);
  eval::detail::append(m, eval::detail::extrude({{0.025, -0.01}, {0.06, -0.01}, {0.06, 0.01}, {0.025, 0.01}}, 0.02),
                       eval::detail::translation(0.0, 0.0, 0.04));
  const eval::MeshDistance d(m.vertices, m.triangles);
  CHECK(d.inside(Eigen::Vector3d(0.0275, 0.0, 0.05)));  // in both parts
  CHECK(d.inside(Eigen::Vector3d(0.05, 0.0, 0.05)));    // in the box only
  CHECK(d.inside(Eigen::Vector3d(0.0, 0.0, 0.02)));     // in the cylinder only
  CHECK_FALSE(d.inside(Eigen::Vector3d(0.05, 0.0, 0.07)));
}

TEST_CASE("object generator: the seed split cannot be crossed, and some objects are too wide for any hand") {
  CHECK(eval::split_of(0) == eval::Split::tuning);
  CHECK(eval::split_of(eval::kValidationFirstSeed - 1) == eval::Split::tuning);
  CHECK(eval::split_of(eval::kValidationFirstSeed) == eval::Split::validation);
  CHECK_THROWS_AS(eval::SeedRange(eval::Split::tuning, eval::kValidationFirstSeed - 10, 20), std::invalid_argument);
  CHECK_THROWS_AS(eval::SeedRange(eval::Split::tuning, eval::kValidationFirstSeed, 1), std::invalid_argument);
  CHECK_THROWS_AS(eval::SeedRange(eval::Split::validation, 0, 1), std::invalid_argument);
  const eval::SeedRange v = eval::SeedRange::validation(20);
  CHECK(v.split() == eval::Split::validation);
  CHECK(v[0] == eval::kValidationFirstSeed);
  CHECK(eval::SeedRange::tuning(20)[19] == 19);

  int wide = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    for (const ObjectFamily f : {ObjectFamily::superquadric, ObjectFamily::hull}) {
      const eval::GeneratedObject o = eval::generate_object(f, seed);
      if (o.graspable) continue;
      ++wide;
      Eigen::AlignedBox3d box;
      for (const auto& p : o.mesh.vertices) box.extend(p);
      CHECK(box.sizes().minCoeff() > 0.12);
    }
  }
  CHECK(wide >= 4);
  CHECK(wide <= 30);
}
