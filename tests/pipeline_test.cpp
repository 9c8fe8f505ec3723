#include <doctest/doctest.h>

#include <cmath>

#include "core/errors.h"
#include "core/shapes.h"
#include "pipeline/component.h"
#include "pipeline/limits.h"
#include "test_meshes.h"

using namespace hexcycle;

TEST_CASE("estimate_size: a box's area / size² quads and volume / size³ hexes; kept density counts what §3.1 makes") {
  const SurfaceMesh box = test::build(box_surface(3, 2, 1, 3, 2, 1));  // area 22, volume 6
  const pipeline::SizeEstimate u = pipeline::estimate_size(box, surface::DensityField::uniform(0.1), false);
  CHECK(u.quads == doctest::Approx(22 / 0.01));
  CHECK(u.hexes == doctest::Approx(6 / 0.001));
  CHECK(u.smallest_size == 0.1);
  surface::DensityField keep;
  CHECK(pipeline::estimate_size(box, keep, false).quads == box.num_faces());
  CHECK(pipeline::estimate_size(box, keep, true).quads == 4 * box.num_faces());
  // A size too small to square is an infinite estimate, never a silent zero.
  CHECK(std::isinf(pipeline::estimate_size(box, surface::DensityField::uniform(1e-300), false).quads));
}

TEST_CASE("run_component refuses an output estimated above the limits before any stage, naming how to raise them") {
  const SurfaceMesh box = test::build(box_surface(3, 2, 1, 3, 2, 1));
  pipeline::Options o;
  o.density.type = pipeline::DensityType::uniform;
  o.density.size = 0.01;  // about 220,000 quads, 6 million hexes
  o.limits.max_quads = 1e5;
  const pipeline::ComponentInfo info{"box", "box.obj", {}, 1};
  CHECK_THROWS_WITH_AS(pipeline::check_component(box, info, o), doctest::Contains("job key limits.max_quads, flag --max-quads"),
                       InputError);
  o.limits.max_quads = 1e6;
  o.limits.max_hexes = 1e6;
  CHECK_THROWS_WITH_AS(pipeline::run_component(box, info, o), doctest::Contains("about 6e+06 hexes: more than the limit"),
                       InputError);
  o.hex.enabled = false;  // no hexes asked for
  CHECK_NOTHROW(pipeline::check_component(box, info, o));
}
