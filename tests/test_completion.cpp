// The planner's completion of a single view (trigrasp/planner/completion.hpp) against the
// analytic shapes it stands for: the ellipsoid, the mirror by symmetry, the depth image that
// rules mirrors out, and the flat top's outline.
#include <trigrasp/eval/harness.hpp>
#include <trigrasp/eval/object_generator.hpp>
#include <trigrasp/planner/completion.hpp>
#include <trigrasp/sensor/mesh_view.hpp>
#include <trigrasp/normals.hpp>
#include <trigrasp/sampling.hpp>
#include <trigrasp/search/contact_set.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <limits>
#include <numbers>
#include <numeric>

using namespace trigrasp;

namespace {
// A view's contacts (1 cm voxels, normals facing the camera) and their Normals::plane_offset.
struct ViewContacts {
  std::vector<Contact> contacts;
  std::vector<double> plane_offset;
};
ViewContacts view_contacts_and_offsets(const sensor::View& view, const sensor::Camera& camera) {
  const KdTree tree(view.points);
  const auto sample = voxel_sample(view.points, 0.01);
  NormalOptions no;
  no.viewpoint = camera.position;
  const auto normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
  ViewContacts out{ContactSet::from_sample(view.points, sample, normals).contacts(), {}};
  for (std::size_t k = 0; k < normals.size(); ++k)  // from_sample keeps the valid normals, in order
    if (normals.valid(k)) out.plane_offset.push_back(normals.plane_offset[k]);
  return out;
}
std::vector<Contact> view_contacts(const sensor::View& view, const sensor::Camera& camera) {
  return view_contacts_and_offsets(view, camera).contacts;
}

// A mesh (centred on the origin, z up) placed at `centre` turned by `heading` about the vertical,
// seen by the iCub's eyes with the shared views' noise: the truth, the view and its completion.
struct SeenSolid {
  io::TriangleMesh world;
  sensor::Camera camera;
  sensor::View view;
  ContactSet contacts;
  std::vector<double> offsets;
  detail::CompletedView completed;
};
SeenSolid see_solid(const io::TriangleMesh& mesh, const Eigen::Vector3d& centre, double heading) {
  SeenSolid out;
  const Eigen::Isometry3d placed = Eigen::Translation3d(centre) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ());
  out.world = mesh;
  for (auto& v : out.world.vertices) v = placed * v;
  out.camera = sensor::icub_eyes_looking_at(centre);
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3;  // as in the shared views
  out.view = sensor::render_mesh(out.world.vertices, out.world.triangles, Eigen::Isometry3d::Identity(), out.camera, noise, 3);
  if (out.view.points.size() < 3) return out;
  ViewContacts seen = view_contacts_and_offsets(out.view, out.camera);
  out.contacts = ContactSet(seen.contacts);
  out.offsets = std::move(seen.plane_offset);
  out.completed = detail::complete_view(out.view.points, Eigen::Isometry3d::Identity(), out.camera.position,
                                        std::span<const Contact>(out.contacts.contacts()), Eigen::Vector3d::UnitZ(), 0.005);
  return out;
}

// An L-shaped prism 80 mm tall (no symmetry), centred on the origin.
io::TriangleMesh l_prism() {
  io::TriangleMesh m = eval::detail::extrude(
      {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.06, 0.0), Eigen::Vector2d(0.06, 0.022), Eigen::Vector2d(0.022, 0.022),
       Eigen::Vector2d(0.022, 0.05), Eigen::Vector2d(0.0, 0.05)},
      0.08);
  for (auto& v : m.vertices) v -= Eigen::Vector3d(0.03, 0.025, 0.04);
  return m;
}
}  // namespace

TEST_CASE("the object ellipsoid completes a single view of a sphere by symmetry") {
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);
  const double radius = 0.035;
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  const sensor::View view = sensor::render({sensor::Sphere{centre, radius}}, camera);
  const Ellipsoid e = detail::cloud_ellipsoid(view.points, Eigen::Isometry3d::Identity(), camera.position);
  // The mirror of the visible cap about the plane of its rim is the hidden cap: centre and
  // semi-axes close to the sphere's. The cap a camera at distance D sees is a little under a
  // hemisphere (its rim R^2 / D = 2.7 mm in front of the centre), and the rim is taken at the
  // 99th percentile of depth: the centre comes out a few millimetres toward the camera.
  const double toward_camera = (centre - e.centre).dot((centre - camera.position).normalized());
  CHECK(toward_camera > 0.0);
  CHECK((e.centre - centre).norm() < 0.008);
  // The covariance of the visible cap alone puts the centre far in front (the old ellipsoid).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : view.points) mean += p / static_cast<double>(view.points.size());
  CHECK((mean - centre).norm() > 2.0 * (e.centre - centre).norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.inverse_shape);
  for (int k = 0; k < 3; ++k) CHECK(1.0 / std::sqrt(es.eigenvalues()[k]) == doctest::Approx(radius).epsilon(0.15));
  // With the normals (all of a sphere's pass through its centre) the centre is closer still.
  const auto contacts = view_contacts(view, camera);
  const Ellipsoid with_normals = detail::cloud_ellipsoid(view.points, Eigen::Isometry3d::Identity(), camera.position, contacts);
  MESSAGE("sphere: centre " << (e.centre - centre).norm() * 1e3 << " mm off from the rim, " << (with_normals.centre - centre).norm() * 1e3
                            << " mm from the normals");
  CHECK((with_normals.centre - centre).norm() < 0.003);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es2(with_normals.inverse_shape);
  for (int k = 0; k < 3; ++k) CHECK(1.0 / std::sqrt(es2.eigenvalues()[k]) == doctest::Approx(radius).epsilon(0.15));
}

TEST_CASE("the object ellipsoid completes a single view of a standing can about its silhouette") {
  // A soup can seen from the iCub's eyes, from above and in front: the deepest visible points are
  // the back of its top, well behind its centre, so the rim estimate is too deep; the normals
  // (the side's through the axis, the top's along it) find the centre.
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);
  const double radius = 0.034, height = 0.102;
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  const sensor::View view =
      sensor::render({sensor::Cylinder{centre - Eigen::Vector3d(0, 0, height / 2), Eigen::Vector3d::UnitZ(), radius, height}}, camera);
  REQUIRE(view.points.size() > 1000);
  const Ellipsoid rim_only = detail::cloud_ellipsoid(view.points, Eigen::Isometry3d::Identity(), camera.position);
  const Ellipsoid e = detail::cloud_ellipsoid(view.points, Eigen::Isometry3d::Identity(), camera.position, view_contacts(view, camera));
  MESSAGE("can: ellipsoid centre " << (e.centre - centre).norm() * 1e3 << " mm from the can's (rim only: "
                                   << (rim_only.centre - centre).norm() * 1e3 << " mm)");
  CHECK((rim_only.centre - centre).norm() > 0.015);
  CHECK((e.centre - centre).norm() < 0.008);
  // Along the axis: sqrt(3) sigma lies between that of the side alone (h / 2) and that of the two
  // caps alone (0.87 h); seen from above, the view is mostly the top, reflected to the bottom.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.inverse_shape);
  const double along = 1.0 / std::sqrt(Eigen::Vector3d::UnitZ().dot(e.inverse_shape * Eigen::Vector3d::UnitZ()));
  MESSAGE("can: semi-axes " << 1e3 / std::sqrt(es.eigenvalues()[0]) << " " << 1e3 / std::sqrt(es.eigenvalues()[1]) << " "
                            << 1e3 / std::sqrt(es.eigenvalues()[2]) << " mm, along the axis " << along * 1e3 << " mm");
  CHECK(along < 0.87 * height);
  CHECK(along > 0.5 * height);
}

TEST_CASE("view symmetry: the half turn about a vertical axis keeps heights and undoes itself, and without an axis it is the point reflection") {
  detail::ViewSymmetry half_turn{Eigen::Vector3d(-0.3, 0.02, -0.05), Eigen::Vector3d::UnitZ()};
  detail::ViewSymmetry point{half_turn.centre, Eigen::Vector3d::Zero()};
  for (const Eigen::Vector3d& p : std::vector<Eigen::Vector3d>{{-0.27, 0.05, 0.01}, {-0.35, -0.01, -0.09}}) {
    const Eigen::Vector3d m = half_turn.mirror(p);
    CHECK(m.z() == doctest::Approx(p.z()));
    CHECK((m.head<2>() + p.head<2>() - 2.0 * half_turn.centre.head<2>()).norm() < 1e-12);  // opposite across the axis
    CHECK((half_turn.mirror(m) - p).norm() < 1e-12);
    CHECK((point.mirror(p) - (2.0 * point.centre - p)).norm() < 1e-12);
  }
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  CHECK(half_turn.mirror_direction(n).norm() == doctest::Approx(1.0));
  CHECK((half_turn.mirror_direction(n) - Eigen::Vector3d(-n.x(), -n.y(), n.z())).norm() < 1e-12);
}

TEST_CASE("the view's depth image allows a sphere's hidden back and rules out points in front of it or off its silhouette") {
  const Eigen::Vector3d centre(-0.3, 0.02, -0.05);
  const double radius = 0.04;
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3;  // as in the shared views
  noise.max_incidence = 1.4;       // and pixels dropped at grazing angles
  const sensor::View view = sensor::render({sensor::Sphere{centre, radius}}, camera, noise, 3);
  REQUIRE(view.points.size() > 500);
  const Eigen::Vector3d toward = (centre - camera.position).normalized();
  const detail::ViewDepth depth(view.points, camera.position, toward, 0.005);
  Rng rng(9);
  int back = 0, back_allowed = 0, front = 0, front_allowed = 0, off = 0, off_allowed = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Eigen::Vector3d p = centre + radius * u;
    // Seen or hidden by the sphere itself, the camera being near; away from the silhouette's
    // rim, where the view's own pixels thin out.
    const Eigen::Vector3d to_camera = (camera.position - p).normalized();
    const double facing = u.dot(to_camera);
    if (facing < -0.3) {  // on the hidden back: behind the seen surface
      ++back;
      back_allowed += depth.could_be_hidden(p, 0.01);
    } else if (facing > 0.6) {
      // 25 mm nearer the camera on its line of sight: in the free space before the seen
      // surface (the depth image takes the nearest range of 3 x 3 cells, 7.5 mm on each side,
      // which on a surface this steep is up to 10 mm nearer: with the 10 mm tolerance, 5 to spare).
      ++front;
      front_allowed += depth.could_be_hidden(p + 0.025 * to_camera, 0.01);
    }
    // Beside the sphere, 1.5 radii off the line of sight: the sensor would have seen it.
    const Eigen::Vector3d side = (u - u.dot(toward) * toward).normalized();
    if (side.allFinite()) {
      ++off;
      off_allowed += depth.could_be_hidden(centre + 1.5 * radius * side, 0.01);
    }
  }
  REQUIRE(back > 500);
  REQUIRE(front > 500);
  CHECK(back_allowed == back);
  CHECK(front_allowed == 0);
  CHECK(off_allowed == 0);
  CHECK(off > 500);
}

// The completion judged against the analytic shapes it stands for: every seen point's mirror
// should lie on the hidden side of the true surface.
TEST_CASE("complete_view: a standing can's and a sphere's mirrored views lie on the true surfaces, closer with the vertical axis") {
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  const double radius = 0.034, height = 0.102;
  const sensor::Cylinder can{centre - Eigen::Vector3d(0, 0, height / 2), Eigen::Vector3d::UnitZ(), radius, height};
  auto can_distance = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d l = p - can.base;
    const double r = std::hypot(l.x(), l.y());
    const double side = std::abs(r - radius), cap = std::min(std::abs(l.z()), std::abs(l.z() - height));
    return r <= radius ? std::min(side, cap) : std::hypot(r - radius, std::max({0.0, -l.z(), l.z() - height}));
  };
  const double sphere_radius = 0.035;
  auto sphere_distance = [&](const Eigen::Vector3d& p) { return std::abs((p - centre).norm() - sphere_radius); };
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3;
  for (const bool is_can : {true, false}) {
    const sensor::View view = is_can ? sensor::render({can}, camera, noise, 5) : sensor::render({sensor::Sphere{centre, sphere_radius}}, camera, noise, 5);
    REQUIRE(view.points.size() > 1000);
    const auto contacts = view_contacts(view, camera);
    double median[2] = {0.0, 0.0};
    for (const int with_axis : {0, 1}) {
      const detail::CompletedView c = detail::complete_view(view.points, Eigen::Isometry3d::Identity(), camera.position, contacts,
                                                            Eigen::Vector3d(0.0, 0.0, with_axis ? 1.0 : 0.0));
      std::vector<double> error;
      for (const Contact& k : contacts) {
        const Eigen::Vector3d m = c.symmetry.mirror(k.position);
        error.push_back(is_can ? can_distance(m) : sphere_distance(m));
        CHECK(std::abs(c.symmetry.mirror_direction(k.normal).norm() - 1.0) < 1e-12);
      }
      std::nth_element(error.begin(), error.begin() + static_cast<std::ptrdiff_t>(error.size() / 2), error.end());
      median[with_axis] = error[error.size() / 2];
    }
    MESSAGE(std::string(is_can ? "can" : "sphere") << ": mirrored contacts' median distance to the true surface " << median[1] * 1e3
                                        << " mm with the vertical axis, " << median[0] * 1e3 << " mm by point reflection");
    // The can's rims are sharp and its normals there blurred: a little more than the sphere.
    CHECK(median[1] < (is_can ? 0.0025 : 0.0015));
    if (is_can) CHECK(median[1] < 0.6 * median[0]);
  }
}

// mirror_contacts mirrors each contact from its fitted plane: on the same noisy views a seen
// point's depth noise goes into its mirror whole, its neighbourhood's fitted plane
// (Normals::plane_offset) averages it away.
TEST_CASE(
    "complete_view: mirrors made from the contacts' fitted planes lie closer to a noisy can's and sphere's true "
    "backs") {
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  const double radius = 0.034, height = 0.102;
  const sensor::Cylinder can{centre - Eigen::Vector3d(0, 0, height / 2), Eigen::Vector3d::UnitZ(), radius, height};
  const double sphere_radius = 0.035;
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3;
  for (const bool is_can : {true, false}) {
    const sensor::View view = is_can ? sensor::render({can}, camera, noise, 7)
                                     : sensor::render({sensor::Sphere{centre, sphere_radius}}, camera, noise, 7);
    const auto [contacts, offsets] = view_contacts_and_offsets(view, camera);
    REQUIRE(offsets.size() == contacts.size());
    REQUIRE(contacts.size() > 30);
    const detail::CompletedView c = detail::complete_view(view.points, Eigen::Isometry3d::Identity(), camera.position,
                                                          contacts, Eigen::Vector3d::UnitZ());
    // Distance to the true side wall (the can's rims left out: their mirrors err by the rim's
    // blurred normals, not by the noise) or sphere.
    auto error = [&](const Eigen::Vector3d& m) {
      const Eigen::Vector3d l = m - centre;
      return is_can ? std::hypot(l.x(), l.y()) - radius : l.norm() - sphere_radius;
    };
    std::vector<double> raw, from_plane;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      if (is_can && std::abs((contacts[k].position - centre).z()) > 0.5 * height - 0.01) continue;
      raw.push_back(error(c.symmetry.mirror(contacts[k].position)));
      from_plane.push_back(error(c.symmetry.mirror(detail::on_fitted_plane(contacts[k], offsets[k]).position)));
      // Moved along the normal only: the mirrored normal is the seen one's.
      CHECK((detail::on_fitted_plane(contacts[k], offsets[k]).normal - contacts[k].normal).norm() == 0.0);
    }
    auto mean = [](const std::vector<double>& e) {
      return std::accumulate(e.begin(), e.end(), 0.0) / static_cast<double>(e.size());
    };
    auto spread = [&](const std::vector<double>& e) {
      double sum = 0.0;
      for (const double x : e) sum += (x - mean(e)) * (x - mean(e));
      return std::sqrt(sum / static_cast<double>(e.size()));
    };
    MESSAGE(std::string(is_can ? "can" : "sphere")
            << ", " << raw.size() << " mirrors off the true surface (mean, sd): from the seen points "
            << mean(raw) * 1e3 << ", " << spread(raw) * 1e3 << " mm; from their fitted planes "
            << mean(from_plane) * 1e3 << ", " << spread(from_plane) * 1e3 << " mm");
    CHECK(spread(from_plane) < 0.7 * spread(raw));
    // A convex surface's fitted plane lies a little inside it (rho^2 / (4 R) = 0.30 mm on this
    // sphere: Normals::plane_offset), which mirror_outset's default makes up for.
    CHECK(mean(raw) - mean(from_plane) > 0.0);
    CHECK(mean(raw) - mean(from_plane) < 0.0006);
  }
}

// The outline's hull and its smallest rectangle against brute force: every point inside the
// hull and every direction's farthest point a hull vertex; the rectangle's area the least of
// the bounding boxes over a fine sweep of turns, and a turned rectangle's own centre and area.
TEST_CASE("flat_top: a box's and a can's top outline is flat and centred on the true axis, a sphere's cap is round") {
  const Eigen::Vector3d centre(-0.3, 0.02, -0.05);
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  const eval::HarnessOptions harness;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (const int shape : {0, 1, 2}) {
    double worst_error = 0.0, worst_flatness = 1.0, best_flatness = 0.0;
    double mean_axis_error = 0.0;
    for (int k = 0; k < 8; ++k) {
      sensor::Box box;  // the gelatin box's size, lying flat, turned by the heading
      box.centre = centre;
      box.rotation = Eigen::AngleAxisd(0.25 * std::numbers::pi * k + 0.1, up).toRotationMatrix();
      box.half_extents = Eigen::Vector3d(0.0445, 0.0365, 0.014);
      const sensor::Cylinder can{centre - Eigen::Vector3d(0, 0, 0.051), up, 0.0335, 0.102};
      const sensor::Sphere sphere{centre, 0.037};
      const std::vector<sensor::Shape> shapes = shape == 0 ? std::vector<sensor::Shape>{box}
                                                : shape == 1 ? std::vector<sensor::Shape>{can}
                                                             : std::vector<sensor::Shape>{sphere};
      const sensor::View view = sensor::render(shapes, camera, harness.noise, 1000 * static_cast<std::uint64_t>(k) + 1);
      REQUIRE(view.points.size() > 500);
      const Eigen::Vector3d toward = (centre - camera.position).normalized();
      const auto top = detail::flat_top(view.points, up, toward, camera.position);
      REQUIRE(top.has_value());
      worst_flatness = std::min(worst_flatness, top->flatness);
      best_flatness = std::max(best_flatness, top->flatness);
      const Eigen::Vector2d error = (top->middle - centre).head<2>();
      worst_error = std::max(worst_error, error.norm());
      // The completion's axis with the outline, against the same truth.
      const auto contacts = view_contacts(view, camera);
      const detail::CompletedView c = detail::complete_view(view.points, Eigen::Isometry3d::Identity(), camera.position, contacts, up);
      mean_axis_error += (c.symmetry.centre - centre).head<2>().norm() / 8.0;
    }
    MESSAGE(std::string(shape == 0 ? "box" : shape == 1 ? "can" : "sphere") << ": flatness " << worst_flatness << " to " << best_flatness
            << ", outline middle off the axis by at most " << worst_error * 1e3 << " mm, the completion's axis by "
            << mean_axis_error * 1e3 << " mm (mean)");
    if (shape < 2) {
      CHECK(worst_flatness == 1.0);
      CHECK(worst_error < 0.001);
      CHECK(mean_axis_error < 0.0008);
    } else {
      CHECK(best_flatness == 0.0);  // the sphere keeps the contacts' own weighting
    }
  }
}

// A mirrored contact with an outset lies that much farther out: on a cylinder's half turn about
// its axis, at the radius plus the outset, its normal still radial.
TEST_CASE("ViewSymmetry moves a mirrored contact out along its mirrored normal by the outset") {
  detail::ViewSymmetry s;
  s.centre = Eigen::Vector3d(-0.3, 0.0, 0.1);
  s.axis = Eigen::Vector3d::UnitZ();
  for (int k = 0; k < 12; ++k) {
    const double a = 0.5 * k;
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
    const Contact c{s.centre + 0.0335 * radial + Eigen::Vector3d(0, 0, 0.01 * k), radial};
    const Contact m = s.mirror(c, 0.002);
    const Eigen::Vector3d from_axis = m.position - s.centre;
    CHECK(std::hypot(from_axis.x(), from_axis.y()) == doctest::Approx(0.0355).epsilon(1e-9));
    CHECK(from_axis.z() == doctest::Approx(0.01 * k).epsilon(1e-9));
    CHECK((m.normal + radial).norm() < 1e-12);  // the far side, facing away
    CHECK((s.mirror(c).position - (m.position - 0.002 * m.normal)).norm() < 1e-12);
  }
}

// What the completion predicts of the hidden side, against the truth, on analytic shapes turned
// to several headings in front of the iCub: the mirrored contacts it keeps (those the view's depth
// image allows; no outset, so that only the prediction is measured) and their distance to the
// true surface (exact, by brute force over the mesh). A box, a round and an elliptic cylinder and
// a sphere are symmetric under the half turn about their vertical axis, so the prediction can be
// right and must be; an L-shaped prism has no such symmetry, and its figures are reported only
// (the depth image refuses some of its mirrors, not all: the wrong back it keeps is the
// "pad off the surface" failure of the corpus's extrusions).
TEST_CASE("complete_view against analytic shapes seen from several headings: the hidden surface it predicts and the truth") {
  struct Solid {
    const char* name;
    io::TriangleMesh mesh;  // centred on the origin, z up
    bool prism;             // its walls placed by its top's outline, not the half turn
  };
  // The L has no symmetry: its walls are placed by its top's outline, as the box's and the
  // cylinders' are; the sphere's back by the half turn.
  const std::vector<Solid> solids{{"box", eval::detail::superquadric(0.022, 0.032, 0.04, 0.1, 0.1), true},
                                  {"cylinder", eval::detail::superquadric(0.03, 0.03, 0.05, 0.1, 1.0), true},
                                  {"elliptic cylinder", eval::detail::superquadric(0.02, 0.036, 0.05, 0.1, 1.0), true},
                                  {"sphere", eval::detail::superquadric(0.035, 0.035, 0.035, 1.0, 1.0), false},
                                  {"L-shaped prism", l_prism(), true}};
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);
  CompletionOptions options;
  options.mirror_outset = 0.0;
  for (const Solid& solid : solids) {
    for (const double heading : {0.0, 0.7, 1.6, 2.5}) {
      const std::string name = solid.name;
      CAPTURE(name);
      CAPTURE(heading);
      const SeenSolid seen = see_solid(solid.mesh, centre, heading);
      REQUIRE(seen.view.points.size() > 500);
      const eval::MeshDistance truth(seen.world.vertices, seen.world.triangles);
      const detail::HiddenSide hidden = detail::mirror_contacts(seen.contacts, seen.offsets, seen.completed, options, 0.01);
      std::vector<double> error;
      for (std::size_t k = 0; k < hidden.mirrors.size(); ++k)
        if (hidden.possible[k]) error.push_back(truth.nearest(hidden.mirrors[k].position).distance);
      REQUIRE(hidden.mirrors.size() > 10);
      const std::size_t kept = error.size();
      double median = std::numeric_limits<double>::infinity(), p90 = median;
      if (kept > 0) {
        std::sort(error.begin(), error.end());
        median = error[kept / 2];
        p90 = error[(kept * 9) / 10];
      }
      MESSAGE(std::string(solid.name) << " at " << heading << " rad: " << kept << " of " << hidden.mirrors.size() << " mirrors kept"
                                     << std::string(hidden.trusted ? "" : " (too few: the symmetry is not trusted)")
                                     << std::string(seen.completed.outline.empty() ? "" : ", walls under the top's outline")
                                     << ", off the true surface by " << median * 1e3 << " mm (median), " << p90 * 1e3
                                     << " mm (90th percentile)");
      CHECK(seen.completed.outline.empty() == !solid.prism);
      CHECK(hidden.trusted);
      CHECK(median < 0.003);
      CHECK(p90 < 0.008);
    }
  }
}

// The prism's completion on its own: each seen wall's hidden opposite, where its horizontal line
// into the object leaves the top's outline, against the true surface and its normal; and the
// solids whose walls do not stand under their top's edge, which the half turn completes instead.
TEST_CASE("TopOutline: a prism's hidden walls lie under its top's outline, and a frustum, a bowl or a sphere is not taken for a prism") {
  const Eigen::Vector3d centre(-0.3, 0.02, -0.05);
  auto centred = [](io::TriangleMesh m, double height) {
    for (auto& v : m.vertices) v.z() -= 0.5 * height;
    return m;
  };
  // A T-shaped extrusion 30 mm tall, lying flat: no half turn maps it onto itself.
  const io::TriangleMesh flat_t = centred(eval::detail::extrude({Eigen::Vector2d(-0.012, -0.04), Eigen::Vector2d(0.012, -0.04),
                                                                Eigen::Vector2d(0.012, 0.015), Eigen::Vector2d(0.045, 0.015),
                                                                Eigen::Vector2d(0.045, 0.04), Eigen::Vector2d(-0.045, 0.04),
                                                                Eigen::Vector2d(-0.045, 0.015), Eigen::Vector2d(-0.012, 0.015)},
                                                               0.03),
                                          0.03);
  for (const auto& [name, mesh] : {std::pair{"L-shaped prism", l_prism()}, std::pair{"flat T", flat_t}}) {
    for (const double heading : {0.3, 1.2, 2.1, 3.0, 4.4}) {
      CAPTURE(name);
      CAPTURE(heading);
      const SeenSolid seen = see_solid(mesh, centre, heading);
      REQUIRE_FALSE(seen.completed.outline.empty());
      const eval::MeshDistance truth(seen.world.vertices, seen.world.triangles);
      std::vector<double> error, turn;
      for (std::size_t k = 0; k < seen.contacts.size(); ++k) {
        const auto across = seen.completed.outline.opposite(detail::on_fitted_plane(seen.contacts[k], seen.offsets[k]));
        if (!across) continue;
        const auto near = truth.nearest(across->position);
        error.push_back(near.distance);
        turn.push_back(std::acos(std::clamp(near.normal.dot(across->normal), -1.0, 1.0)));
      }
      REQUIRE(error.size() > 20);
      std::sort(error.begin(), error.end());
      std::sort(turn.begin(), turn.end());
      const double median = error[error.size() / 2], p90 = error[error.size() * 9 / 10];
      MESSAGE(std::string(name) << " at " << heading << " rad: " << error.size() << " walls placed, off the true surface by " << median * 1e3
                   << " mm (median), " << p90 * 1e3 << " mm (90th percentile); normals off by " << turn[turn.size() / 2] * 180 / std::numbers::pi
                   << " degrees (median)");
      CHECK(median < 0.0015);
      CHECK(p90 < 0.004);
      CHECK(turn[turn.size() / 2] < 0.2);
      // `up` need not be unit: three times it gives the same walls.
      double top = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& p : seen.view.points) top = std::max(top, p.z());
      const detail::TopOutline unit(seen.view.points, Eigen::Vector3d::UnitZ(), top - 0.002);
      const detail::TopOutline tripled(seen.view.points, 3.0 * Eigen::Vector3d::UnitZ(), top - 0.002);
      std::size_t same = 0, placed = 0;
      for (std::size_t k = 0; k < seen.contacts.size(); ++k) {
        const auto a = unit.opposite(seen.contacts[k]), b = tripled.opposite(seen.contacts[k]);
        REQUIRE(a.has_value() == b.has_value());
        if (!a) continue;
        ++placed;
        same += (a->position - b->position).norm() < 1e-9 && (a->normal - b->normal).norm() < 1e-9;
      }
      CHECK(placed > 20);
      CHECK(same == placed);
    }
  }
  // Walls that do not stand under the top's edge: a frustum narrowing upward (its walls outside
  // the top), one widening upward (its top reaches beyond its walls), a bowl (its inside seen
  // under the rim) and a sphere (no flat top: the flatness test refuses it first).
  const std::vector<std::pair<const char*, io::TriangleMesh>> not_prisms{
      {"frustum", centred(eval::detail::revolve({{0.0, 0.0}, {0.045, 0.0}, {0.02, 0.08}, {0.0, 0.08}}, 64), 0.08)},
      {"inverted frustum", centred(eval::detail::revolve({{0.0, 0.0}, {0.025, 0.0}, {0.045, 0.08}, {0.0, 0.08}}, 64), 0.08)},
      {"bowl", centred(eval::detail::revolve({{0.0, 0.0}, {0.04, 0.0}, {0.05, 0.05}, {0.045, 0.05}, {0.035, 0.005}, {0.0, 0.005}}, 64),
                       0.05)},
      {"sphere", eval::detail::superquadric(0.035, 0.035, 0.035, 1.0, 1.0)}};
  for (const auto& [name, mesh] : not_prisms) {
    for (const double heading : {0.3, 2.1}) {
      CAPTURE(name);
      CAPTURE(heading);
      const SeenSolid seen = see_solid(mesh, centre, heading);
      REQUIRE(seen.view.points.size() > 300);
      CHECK(seen.completed.outline.empty());
    }
  }
}

// The half turn's centre against the free space of a view of a standing cylinder, seen from
// above as the iCub sees it: a fit moved 12 mm off the true axis to either side puts mirrors off
// the silhouette, one moved toward the sensor puts them in front of the seen surface, and one
// moved away lifts the mirrored rim above the top's silhouette; the free-space check brings each
// back, and keeps the true axis.
TEST_CASE("free_space_centre: a half turn's centre moved 12 mm off a cylinder's axis comes back within 4 mm, and the true axis stays") {
  const Eigen::Vector3d centre(-0.3, 0.02, -0.05);
  const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3;  // as in the shared views
  io::TriangleMesh cylinder = eval::detail::superquadric(0.03, 0.03, 0.05, 0.1, 1.0);
  for (auto& v : cylinder.vertices) v += centre;
  const sensor::View view = sensor::render_mesh(cylinder.vertices, cylinder.triangles, Eigen::Isometry3d::Identity(), camera, noise, 3);
  REQUIRE(view.points.size() > 500);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d along = centre - camera.position;
  along = (along - along.dot(up) * up).normalized();  // horizontal, away from the sensor
  const Eigen::Vector3d across = up.cross(along);
  const double cell = 0.005;
  const detail::ViewDepth depth(view.points, camera.position, (centre - camera.position).normalized(), cell);
  const double tolerance = detail::kFreeSpaceTolerance * cell;
  auto horizontal_error = [&](const Eigen::Vector3d& c) {
    const Eigen::Vector3d e = c - centre;
    return (e - e.dot(up) * up).norm();
  };
  // The true axis is contradicted by almost nothing, and kept.
  const std::size_t at_truth = detail::contradicted_mirrors(view.points, centre, up, depth, tolerance);
  CHECK(static_cast<double>(at_truth) < 0.01 * static_cast<double>(view.points.size()));
  CHECK(horizontal_error(detail::free_space_centre(view.points, centre, up, along, across, depth, tolerance)) < 0.0015);
  for (const Eigen::Vector3d& moved : {Eigen::Vector3d(0.012 * across), Eigen::Vector3d(-0.012 * across), Eigen::Vector3d(-0.012 * along),
                                       Eigen::Vector3d(0.012 * along)}) {
    CAPTURE(moved.transpose());
    const Eigen::Vector3d fit = centre + moved;
    CHECK(detail::contradicted_mirrors(view.points, fit, up, depth, tolerance) > 10 * (at_truth + 1));
    const Eigen::Vector3d checked = detail::free_space_centre(view.points, fit, up, along, across, depth, tolerance);
    MESSAGE("fit " << moved.norm() * 1e3 << " mm off the axis, checked: " << horizontal_error(checked) * 1e3 << " mm");
    CHECK(horizontal_error(checked) < 0.004);
  }
}
