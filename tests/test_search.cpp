// Triplet search: the swarm and random search against the exhaustive optimum on sampled
// single views of a sphere, a box and a cylinder; determinism; deadlines; bad input.
#include "support/clouds.hpp"

#include <trigrasp/normals.hpp>
#include <trigrasp/sampling.hpp>
#include <trigrasp/search/dpso.hpp>
#include <trigrasp/search/search.hpp>
#include <trigrasp/search/shapes.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <string>

using namespace trigrasp;

namespace {

const double kMu = std::tan(0.8);  // the authors' cone half-angle, 0.8 rad
const Eigen::Vector3d kObject(-0.32, 0.0, -0.05);

ContactSet view_contacts(const sensor::Shape& shape, double leaf = 0.01) {
  sensor::NoiseModel nm;
  nm.max_incidence = 80.0 * std::numbers::pi / 180.0;
  const auto camera = sensor::icub_eyes_looking_at(kObject);
  const auto view = sensor::render({shape}, camera, nm, 7);
  const KdTree tree(view.points);
  const auto sample = voxel_sample(view.points, leaf);
  NormalOptions o;
  o.radius = 0.01;
  o.viewpoint = camera.position;
  const auto normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), o);
  return ContactSet::from_sample(view.points, sample, normals);
}

sensor::Shape sphere() { return sensor::Sphere{kObject, 0.035}; }
sensor::Shape box() {
  sensor::Box b;
  b.centre = kObject;
  b.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.half_extents = {0.025, 0.035, 0.04};
  return b;
}
sensor::Shape cylinder() {
  sensor::Cylinder c;
  c.base = kObject - Eigen::Vector3d(0, 0, 0.05);
  c.radius = 0.03;
  c.height = 0.1;
  return c;
}

GraspObjective<> objective(int shape, double weight = 1.0) {
  GraspObjective<> o;
  o.mu = kMu;
  o.desired_shape = shape;
  o.weight = weight;
  return o;
}

SearchOptions options(std::uint64_t seed, double budget = 10.0) {
  SearchOptions s;
  s.seed = seed;
  s.time_budget = budget;
  return s;
}

// An independent check of a returned triplet.
void check_triplet(const ContactSet& contacts, const ScoredTriplet& s, const GraspObjective<>& o) {
  const Triplet t = contacts.triplet(s.indices);
  CHECK(is_force_closure(t, o.mu));
  CHECK(o.spacing.admits(t));
  // Fragile (force closure only with cones wider than atan(mu) less normal_error): the penalty on top.
  const bool robust = o.normal_error <= 0.0 || is_force_closure(t, std::tan(std::atan(o.mu) - o.normal_error));
  CHECK(s.evaluation.robust == robust);
  CHECK(s.evaluation.cost == doctest::Approx(o.size_cost(triangle_area(t)) + o.weight * o.shape_cost(t, o.mu, o.desired_shape) +
                                             (robust ? 0.0 : o.fragile_penalty)));
  CHECK(s.indices[0] < s.indices[1]);
  CHECK(s.indices[1] < s.indices[2]);
}

}  // namespace

TEST_CASE("on sampled views every returned triplet is force closure, in spacing, and of the shape asked when one exists") {
  struct Case {
    std::string name;
    sensor::Shape shape;
  };
  const Case cases[] = {{"sphere", sphere()}, {"box", box()}, {"cylinder", cylinder()}};
  for (const auto& c : cases) {
    const ContactSet contacts = view_contacts(c.shape);
    CAPTURE(c.name);
    REQUIRE(contacts.size() > 50);
    // Brute force over every triplet: how many feasible triplets each shape has.
    std::array<std::size_t, 4> feasible_by_shape{};
    std::size_t feasible = 0;
    for (PointIndex i = 0; i < contacts.size(); ++i) {
      for (PointIndex j = i + 1; j < contacts.size(); ++j) {
        for (PointIndex k = j + 1; k < contacts.size(); ++k) {
          const auto e = objective(0).evaluate(contacts.triplet({i, j, k}));
          if (e.feasible()) {
            ++feasible;
            ++feasible_by_shape[static_cast<std::size_t>(e.shape)];
          }
        }
      }
    }
    int shapes_found = 0;
    for (int m = 0; m <= 3; ++m) {
      CAPTURE(m);
      // A large w makes the optimum of shape m whenever any feasible triplet has that shape.
      const auto obj = objective(m, 1e3);
      const auto exact = ExhaustiveSearch{}.run(contacts, obj, options(1));
      CHECK(exact.stop == SearchStop::Exhausted);
      const auto swarm = Dpso{}.run(contacts, obj, options(7));
      const auto random = RandomSearch{}.run(contacts, obj, [] {
        auto o = options(7);
        o.max_evaluations = 20000;
        return o;
      }());
      for (const auto* r : {&exact, &swarm, &random}) {
        for (const auto& s : r->best) check_triplet(contacts, s, obj);
      }
      if (!exact.found()) {
        CHECK_FALSE(swarm.found());  // nothing feasible exists for anyone to find
        continue;
      }
      REQUIRE(swarm.found());
      CHECK(swarm.best[0].evaluation.cost >= exact.best[0].evaluation.cost - 1e-12);  // exhaustive is the optimum
      CHECK((exact.best[0].evaluation.shape == m) == (feasible_by_shape[static_cast<std::size_t>(m)] > 0));
      if (exact.best[0].evaluation.shape == m) {
        ++shapes_found;
        // The swarm must find the shape unless it is a needle: under 0.1% of the feasible triplets.
        const double share = static_cast<double>(feasible_by_shape[static_cast<std::size_t>(m)]) / static_cast<double>(feasible);
        if (share >= 1e-3) {
          CHECK(swarm.best[0].evaluation.shape == m);
        } else {
          MESSAGE(c.name << ": shape " << m << " is " << feasible_by_shape[static_cast<std::size_t>(m)] << " of " << feasible
                         << " feasible triplets; the swarm found shape " << swarm.best[0].evaluation.shape);
        }
      }
    }
    MESSAGE(c.name << ": " << contacts.size() << " contacts, shapes with a triplet: " << shapes_found);
    CHECK(shapes_found >= 1);
  }
}

TEST_CASE("the swarm reaches the exhaustive optimum for most seeds on small clouds") {
  const ContactSet contacts = view_contacts(cylinder(), 0.006);  // a few hundred contacts
  REQUIRE(contacts.size() >= 200);
  const auto obj = objective(2);
  const auto exact = ExhaustiveSearch{}.run(contacts, obj, options(1));
  REQUIRE(exact.found());
  const double c_star = exact.best[0].evaluation.cost;
  int reached = 0;
  const int seeds = 10;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto r = Dpso{}.run(contacts, obj, options(static_cast<std::uint64_t>(seed)));
    if (r.found() && r.best[0].evaluation.cost <= c_star + 1e-12) ++reached;
  }
  MESSAGE("swarm reached c* = " << c_star << " in " << reached << " of " << seeds << " seeds on " << contacts.size()
                                << " contacts (exhaustive evaluated " << exact.evaluations << ")");
  CHECK(reached >= 8);
}

TEST_CASE("same seed gives the same answer and the four shapes give the same triplets on 1 or 4 threads") {
  const ContactSet contacts = view_contacts(box());
  const auto obj = objective(1);
  const auto a = Dpso{}.run(contacts, obj, options(42));
  const auto b = Dpso{}.run(contacts, obj, options(42));
  REQUIRE(a.found());
  CHECK(a.best[0].indices == b.best[0].indices);
  CHECK(a.evaluations == b.evaluations);
  auto ro = options(42);
  ro.max_evaluations = 5000;
  CHECK(RandomSearch{}.run(contacts, obj, ro).best[0].indices == RandomSearch{}.run(contacts, obj, ro).best[0].indices);

  const std::vector<int> shapes = {0, 1, 2, 3};
  const auto one = search_shapes(Dpso{}, contacts, obj, shapes, options(5), 1);
  const auto four = search_shapes(Dpso{}, contacts, obj, shapes, options(5), 4);
  REQUIRE(one.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(one[k].desired_shape == shapes[k]);
    CHECK(one[k].evaluations == four[k].evaluations);
    REQUIRE(one[k].best.size() == four[k].best.size());
    for (std::size_t i = 0; i < one[k].best.size(); ++i) CHECK(one[k].best[i].indices == four[k].best[i].indices);
  }
  // Different shapes draw different streams.
  CHECK(shape_seed(5, 0) != shape_seed(5, 1));
}

TEST_CASE("keep K returns K distinct triplets in ascending cost") {
  const ContactSet contacts = view_contacts(cylinder());
  auto o = options(3);
  o.keep = 5;
  const auto r = ExhaustiveSearch{}.run(contacts, objective(2), o);
  REQUIRE(r.best.size() == 5);
  for (std::size_t k = 1; k < r.best.size(); ++k) {
    CHECK(r.best[k - 1].evaluation.cost <= r.best[k].evaluation.cost);
    CHECK(r.best[k - 1].indices != r.best[k].indices);
  }
  const auto s = Dpso{}.run(contacts, objective(2), o);
  CHECK(s.best.size() == 5);
}

TEST_CASE("keep_separation keeps triplets pairwise farther apart than it, the optimum first") {
  const ContactSet contacts = view_contacts(cylinder());
  const double separation = 0.02;
  // The triplet distance on an analytic case: a triplet against itself shifted by v is |v| away.
  {
    const Eigen::Vector3d v(0.003, -0.004, 0.0);
    std::vector<Contact> six;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0.05, 0)}) {
      six.push_back({p, Eigen::Vector3d::UnitZ()});
      six.push_back({p + v, Eigen::Vector3d::UnitZ()});
    }
    const ContactSet shifted(six);
    CHECK(detail::BestTriplets::triplet_distance(shifted, {0, 2, 4}, {1, 3, 5}) == doctest::Approx(0.005));
    CHECK(detail::BestTriplets::triplet_distance(shifted, {0, 2, 4}, {0, 2, 4}) == 0.0);
  }
  auto plain = options(3);
  const auto optimum = ExhaustiveSearch{}.run(contacts, objective(2), plain);
  REQUIRE(optimum.found());
  auto o = options(3);
  o.keep = 6;
  o.keep_separation = separation;
  for (const bool swarm : {false, true}) {
    CAPTURE(swarm);
    const auto r = swarm ? Dpso{}.run(contacts, objective(2), o) : ExhaustiveSearch{}.run(contacts, objective(2), o);
    REQUIRE(r.best.size() >= 2);
    if (!swarm) CHECK(r.best.front().indices == optimum.best.front().indices);
    for (std::size_t a = 0; a < r.best.size(); ++a) {
      check_triplet(contacts, r.best[a], objective(2));
      if (a > 0) CHECK(r.best[a - 1].evaluation.cost <= r.best[a].evaluation.cost);
      for (std::size_t b = a + 1; b < r.best.size(); ++b) {
        // Brute force: some contact of one is farther than the separation from all of the other's.
        double farthest = 0.0;
        for (int side = 0; side < 2; ++side) {
          const auto& from = side ? r.best[b].indices : r.best[a].indices;
          const auto& to = side ? r.best[a].indices : r.best[b].indices;
          for (PointIndex i : from) {
            double nearest = 1e9;
            for (PointIndex j : to) nearest = std::min(nearest, (contacts[i].position - contacts[j].position).norm());
            farthest = std::max(farthest, nearest);
          }
        }
        CHECK(farthest > separation);
      }
    }
  }
  // Without a separation, the 6 best include neighbours of the optimum closer than it.
  auto near = options(3);
  near.keep = 6;
  const auto r0 = ExhaustiveSearch{}.run(contacts, objective(2), near);
  bool any_close = false;
  for (std::size_t k = 1; k < r0.best.size(); ++k)
    any_close = any_close || detail::BestTriplets::triplet_distance(contacts, r0.best[0].indices, r0.best[k].indices) <= separation;
  CHECK(any_close);
  auto negative = options(3);
  negative.keep_separation = -0.01;
  CHECK_THROWS_WITH_AS(ExhaustiveSearch{}.run(contacts, objective(2), negative), doctest::Contains("keep_separation"), std::invalid_argument);
}

TEST_CASE("a 1 ms deadline returns in time with the best so far") {
  const ContactSet contacts = view_contacts(cylinder(), 0.003);  // thousands of contacts: exhaustive takes long
  REQUIRE(contacts.size() > 1000);
  auto o = options(1, 0.001);
  const auto t0 = SearchClock::now();
  const auto r = ExhaustiveSearch{}.run(contacts, objective(2), o);
  const double elapsed = std::chrono::duration<double>(SearchClock::now() - t0).count();
  CHECK(r.stop == SearchStop::Deadline);
  CHECK(elapsed < 0.001 + 0.05);  // slack for a loaded machine: the check runs every 4096 evaluations
  const auto d = Dpso{}.run(contacts, objective(2), o);
  CHECK((d.stop == SearchStop::Deadline || d.stop == SearchStop::Stagnation));
  CHECK(d.seconds < 0.001 + 0.05);
  // Four shapes on one thread share one deadline: the last run does not start a budget of its own.
  auto four = options(1, 0.1);
  const auto t1 = SearchClock::now();
  const auto runs = search_shapes(ExhaustiveSearch{}, contacts, objective(2), {0, 1, 2, 3}, four, 1);
  const double all = std::chrono::duration<double>(SearchClock::now() - t1).count();
  for (const auto& run : runs) CHECK(run.stop == SearchStop::Deadline);
  CHECK(all < 0.1 + 0.05);  // four budgets of their own would take 0.4 s
}

TEST_CASE("a flat patch has no force-closure triplet: 'none', with a reason") {
  sensor::Rectangle r;
  r.centre = kObject;
  r.half_size = {0.05, 0.05};
  const ContactSet contacts = view_contacts(r);
  REQUIRE(contacts.size() > 50);
  for (int m = 0; m <= 3; ++m) {
    const auto e = ExhaustiveSearch{}.run(contacts, objective(m), options(1));
    CHECK_FALSE(e.found());
    CHECK(e.stop == SearchStop::Exhausted);
    CHECK(e.reason().find("no force-closure triplet") != std::string::npos);
    const auto d = Dpso{}.run(contacts, objective(m), options(1));
    CHECK_FALSE(d.found());
    CHECK_FALSE(d.reason().empty());
  }
}

TEST_CASE("bad input to the search: a clear error or a clear empty result") {
  const ContactSet contacts = view_contacts(sphere());
  SUBCASE("fewer than 3 contacts") {
    const ContactSet two(std::vector<Contact>{Contact{{0, 0, 0}, {0, 0, 1}}, Contact{{0.02, 0, 0}, {0, 0, 1}}});
    for (const auto& r : {ExhaustiveSearch{}.run(two, objective(1), options(1)), Dpso{}.run(two, objective(1), options(1)),
                          RandomSearch{}.run(two, objective(1), options(1))}) {
      CHECK(r.stop == SearchStop::TooFewContacts);
      CHECK(r.reason().find("fewer than 3") != std::string::npos);
    }
    CHECK(Dpso{}.run(ContactSet{}, objective(1), options(1)).stop == SearchStop::TooFewContacts);
  }
  SUBCASE("missing or invalid normals") {
    CHECK_THROWS_AS(ContactSet(std::vector<Contact>{Contact{{0, 0, 0}, {0, 0, 0}}}), std::invalid_argument);
    CHECK_THROWS_AS(ContactSet(std::vector<Contact>{Contact{{0, 0, 0}, {0, 0, 2}}}), std::invalid_argument);
    const VoxelSample sample = voxel_sample(std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Zero()), 0.01);
    CHECK_THROWS_AS(ContactSet::from_sample(std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Zero()), sample, Normals{}),
                    std::invalid_argument);
  }
  SUBCASE("mu <= 0, a zero deadline, keep 0, a bad shape") {
    auto bad = objective(1);
    bad.mu = 0.0;
    CHECK_THROWS_WITH_AS(Dpso{}.run(contacts, bad, options(1)), doctest::Contains("mu"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(ExhaustiveSearch{}.run(contacts, objective(1), options(1, 0.0)), doctest::Contains("time_budget"),
                         std::invalid_argument);
    auto k0 = options(1);
    k0.keep = 0;
    CHECK_THROWS_AS(RandomSearch{}.run(contacts, objective(1), k0), std::invalid_argument);
    CHECK_THROWS_AS(search_shapes(Dpso{}, contacts, objective(1), {0, 4}, options(1)), std::invalid_argument);
  }
  SUBCASE("K larger than the number of triplets") {
    const ContactSet four(std::vector<Contact>{
        Contact{{0.03, 0, 0}, {1, 0, 0}}, Contact{{-0.015, 0.026, 0}, {-0.5, 0.866025403784, 0}},
        Contact{{-0.015, -0.026, 0}, {-0.5, -0.866025403784, 0}}, Contact{{0, 0, 0.03}, {0, 0, 1}}});
    auto o = options(1);
    o.keep = 100;
    const auto r = ExhaustiveSearch{}.run(four, objective(0), o);
    CHECK(r.evaluations == 4);  // C(4, 3)
    CHECK(r.best.size() <= 4);
    CHECK(r.found());
    const auto d = Dpso{}.run(four, objective(0), o);  // terminates, by stagnation
    CHECK(d.best.size() <= 4);
  }
}
