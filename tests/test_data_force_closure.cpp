// The exact force-closure test against the wrench-space oracle on a real YCB mesh.
#include "support/data.hpp"
#include "support/oracle.hpp"

#include <doctest/doctest.h>

using namespace trigrasp;
using namespace trigrasp::test;

TEST_CASE("the exact test agrees with the wrench-space oracle on the YCB mug (real mesh)") {
  const MeshSurface mug(io::read_obj(data_file("meshes/ycb_025_mug_16k.obj")));
  const auto r = compare_with_oracle([&](Rng& rng) { return mug.sample(rng); }, 50000, 404);
  MESSAGE("ycb mug: " << describe(r));
  CHECK(r.disagreements_outside == 0);
  CHECK(r.exact_force_closure > r.triplets / 20);
  for (std::size_t k = 1; k < r.disagreements_by_edges.size(); ++k) {
    CHECK(r.disagreements_by_edges[k] <= r.disagreements_by_edges[k - 1]);
  }
  if (r.disagreements_by_edges.front() > 0) CHECK(r.disagreements_by_edges.back() < r.disagreements_by_edges.front());
}

TEST_CASE("the OBJ reader reads every shared YCB mesh as a closed, outward-computable surface") {
  for (const char* name : {"ycb_005_tomato_soup_can_simple.obj", "ycb_009_gelatin_box_simple.obj",
                           "ycb_011_banana_simple.obj", "ycb_013_apple_1200faces.obj", "ycb_017_orange_16k.obj",
                           "ycb_025_mug_16k.obj"}) {
    CAPTURE(name);
    const auto mesh = io::read_obj(data_file(std::string("meshes/") + name));
    CHECK(mesh.vertices.size() > 100);
    CHECK(mesh.triangles.size() > 100);
    CHECK(std::abs(mesh.signed_volume()) > 1e-5);  // m^3: a few cm across, so a closed solid
  }
  const auto apple = io::read_obj(data_file("meshes/ycb_013_apple_1200faces.obj"));
  CHECK(apple.vertices.size() == 602);
  CHECK(apple.triangles.size() == 1200);
}
