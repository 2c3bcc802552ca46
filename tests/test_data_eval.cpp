// The evaluation harness's smoke test on a real YCB mesh (the full harness is
// benchmarks/eval_harness.cpp): two headings of the apple, one seed. The sensor's points lie on
// the mesh; the harness plans on each view and judges every planned grasp on the mesh.
#include "support/data.hpp"

#include <trigrasp/eval/harness.hpp>
#include <trigrasp/io/obj.hpp>
#include <trigrasp/io/read_cloud.hpp>
#include <trigrasp/normals.hpp>
#include <trigrasp/sampling.hpp>

#include <filesystem>
#include <numbers>

#include <doctest/doctest.h>

using namespace trigrasp;

TEST_CASE("evaluation harness smoke test: the apple at two headings, planned on the view, judged on the mesh") {
  const eval::ViewPlacement placement = eval::read_view_placement(trigrasp::test::data_file("views/apple_v0.json"));
  CHECK(placement.mesh == "meshes/ycb_013_apple_1200faces.obj");
  const io::TriangleMesh mesh = io::read_obj(trigrasp::test::data_file(placement.mesh));

  // A noise-free view of the real mesh lies on it.
  const eval::MeshDistance truth(mesh.vertices, mesh.triangles, placement.mesh_to_root);
  const auto camera = sensor::icub_eyes_looking_at(truth.bounds().center());
  const sensor::View clean = sensor::render_mesh(mesh.vertices, mesh.triangles, placement.mesh_to_root, camera);
  REQUIRE(clean.points.size() > 1000);
  double worst = 0.0;
  for (std::size_t i = 0; i < clean.points.size(); i += 7) worst = std::max(worst, truth.nearest(clean.points[i]).distance);
  CHECK(worst < 1e-9);

  eval::HarnessOptions options;
  options.views = 2;
  options.seeds = 1;
  const auto trials = eval::evaluate_object("apple", mesh.vertices, mesh.triangles, placement.mesh_to_root, icub_manipulators(), options);
  REQUIRE(trials.size() == 2);
  for (const auto& t : trials) {
    CHECK(t.points > 1000);
    CHECK(t.search_found);  // the apple always has force-closure triplets at mu 0.6
    if (t.planned) {
      // The judge's contacts are mesh points (heading 0 is the placement itself).
      if (t.view == 0) {
        for (const auto& c : t.judgement.actual_contacts) CHECK(truth.nearest(c.position).distance < 1e-9);
      }
      CHECK(t.success == t.judgement.success());
    } else {
      CHECK_FALSE(t.failure.empty());
    }
  }
  const std::string table = eval::markdown_table(trials);
  CHECK(table.find("| apple | 2 |") != std::string::npos);
  CHECK(table.find("**overall**") != std::string::npos);
  MESSAGE(table << eval::failure_summary(trials));
}

TEST_CASE("evaluation harness: every candidate judged, with the swarm's triplets and with uniformly drawn ones") {
  const eval::ViewPlacement placement = eval::read_view_placement(trigrasp::test::data_file("views/apple_v0.json"));
  const io::TriangleMesh mesh = io::read_obj(trigrasp::test::data_file(placement.mesh));
  for (const bool random : {false, true}) {
    CAPTURE(random);
    eval::HarnessOptions options;
    options.views = 1;
    options.seeds = 1;
    options.judge_candidates = true;
    options.random_triplets = random;
    options.plan.fallbacks.reserve_triplets_per_shape = 2;
    // Without clearance: this checks the bookkeeping of the candidates, and on this view the arm
    // reaches none of the three uniformly drawn triplets' hand poses kept clear of the apple.
    options.plan.hand_ik.phalanx_clearance = false;
    // Generous: a sanitizer build spends the default 1 s before a grasp the arm reaches above the table.
    options.plan.time_budget = 30.0;
    options.plan.hand_ik.time_budget = 30.0;
    options.plan.arm.ik.time_budget = 30.0;
    const auto trials = eval::evaluate_object("apple", mesh.vertices, mesh.triangles, placement.mesh_to_root, icub_manipulators(), options);
    REQUIRE(trials.size() == 1);
    const eval::Trial& t = trials.front();
    if (!t.planned) MESSAGE("not planned: " << t.failure);
    REQUIRE(t.planned);
    // The best grasp is one of the candidates: judged alone and among them, the same verdict.
    CHECK(t.candidates >= 1);
    if (t.success) CHECK(t.candidates_passing >= 1);
    CHECK(t.candidates_passing <= t.candidates);
    CHECK(t.clear_candidates_passing <= std::min(t.candidates_clear, t.candidates_passing));
    const std::string table = eval::candidate_table(trials);
    CHECK(table.find("| apple | 1 | " + std::to_string(t.candidates) + " | ") != std::string::npos);
    MESSAGE(table);
  }
}

// The half-turn completion of the YCB gelatin box's views (the harness's 8 headings), against
// the complete mesh: a box's side faces hold its axis only along each face, its top holds it at
// its middle (kTopFaceWeight). Measured: 2.3 mm (4.5 mm with the top weighing as a side).
TEST_CASE("complete_view on the YCB gelatin box: the mirrored contacts lie within 3 mm of the mesh's hidden back") {
  const eval::ViewPlacement placement = eval::read_view_placement(trigrasp::test::data_file("views/gelatin_v0.json"));
  const io::TriangleMesh mesh = io::read_obj(trigrasp::test::data_file(placement.mesh));
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(placement.mesh_to_root * v);
  const Eigen::Vector3d centre = box.center();
  const eval::HarnessOptions harness;
  const PlanOptions po;
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Isometry3d placed = Eigen::Translation3d(centre) * Eigen::AngleAxisd(0.25 * std::numbers::pi * k, Eigen::Vector3d::UnitZ()) *
                                     Eigen::Translation3d(-centre) * placement.mesh_to_root;
    const eval::MeshDistance truth(mesh.vertices, mesh.triangles, placed);
    const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
    const sensor::View view = sensor::render_mesh(mesh.vertices, mesh.triangles, placed, camera, harness.noise, 1000 * static_cast<std::uint64_t>(k) + 1);
    const auto sample = voxel_sample(view.points, po.front_end.voxel_leaf);
    const KdTree tree(view.points);
    NormalOptions no;
    no.radius = po.front_end.normal_radius;
    no.viewpoint = camera.position;
    no.min_neighbours = po.front_end.normal_min_neighbours;
    const auto normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
    const auto contacts = ContactSet::from_sample(view.points, sample, normals);
    const auto completed = detail::complete_view(view.points, Eigen::Isometry3d::Identity(), camera.position,
                                                 std::span<const Contact>(contacts.contacts()), Eigen::Vector3d::UnitZ(), 0.5 * po.front_end.voxel_leaf);
    std::vector<double> distance;
    for (const Contact& c : contacts.contacts()) {
      const Eigen::Vector3d m = completed.symmetry.mirror(c.position);
      if (completed.depth.could_be_hidden(m, po.front_end.voxel_leaf)) distance.push_back(truth.nearest(m).distance);
    }
    REQUIRE(distance.size() > 20);
    std::nth_element(distance.begin(), distance.begin() + static_cast<std::ptrdiff_t>(distance.size() / 2), distance.end());
    sum += distance[distance.size() / 2];
  }
  MESSAGE("gelatin box: mirrored contacts' median distance to the mesh, mean of 8 headings " << sum / 8 * 1e3 << " mm");
  CHECK(sum / 8 < 0.003);
}

TEST_CASE("the mug view shrunk tenfold: the reason names pad misfits, its largest cause, first") {
  // A cloud in the wrong unit or an object smaller than a fingertip: the sampled points are
  // refused because a pad resting on them would go into the cloud, not for want of neighbours.
  const io::CloudFile view = io::read_pcd(trigrasp::test::data_file("views/mug_v0.pcd"));
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& p : view.points) centre += p;
  centre /= static_cast<float>(view.points.size());
  std::vector<Eigen::Vector3f> small;
  for (const auto& p : view.points) small.push_back(centre + 0.1f * (p - centre));
  PlanOptions o;
  REQUIRE(view.viewpoint);
  o.viewpoint = view.viewpoint->position;
  const PlanResult r = plan(small, o);
  CAPTURE(r.reason);
  REQUIRE_FALSE(r.found());
  REQUIRE(r.failed_stage == PlanStage::Normals);
  CHECK(r.pad_misfits > 0);
  CHECK(r.reason.find("fingertip pad") != std::string::npos);
  CHECK(r.reason.find("(0 with fewer") == std::string::npos);
}

TEST_CASE("every shared cloud and view reads under the strict size checks, every point accounted for") {
  namespace fs = std::filesystem;
  int files = 0;
  for (const char* folder : {"clouds", "views"}) {
    for (const auto& entry : fs::directory_iterator(trigrasp::test::data_file(folder))) {
      if (entry.path().extension() != ".pcd") continue;
      CAPTURE(entry.path().string());
      const io::CloudFile c = io::read_cloud(entry.path().string());
      CHECK(c.points.size() + c.dropped_non_finite == c.declared_points());
      ++files;
    }
  }
  CHECK(files >= 48);
}
