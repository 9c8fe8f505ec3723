#include <doctest/doctest.h>

#include <cstdio>

#include "core/handles.h"
#include "core/topology.h"
#include "handle_meshes.h"
#include "hex/complex.h"
#include "hex/handle_cut.h"
#include "hex/mesh_component.h"
#include "test_meshes.h"

using namespace hexcycle;

namespace {

using test::build;

void run(const char* name, const SurfaceMesh& s) {
  const ChordSet chords = compute_chords(s);
  const auto cycles = cutting_cycles(s);
  const hex::HandleCut cut = hex::cut_open(s, chords, cycles);
  std::size_t dq = 0, cq = 0;
  for (const auto& d : cut.discs) dq += d.quads, cq += d.corner_quads;
  hex::HexOptions o;
  o.glue = &cut;
  const hex::MeshAttempt a = hex::mesh_attempt(cut.ball, o, std::nullopt);
  if (a.result)
    MESSAGE(name << ": " << s.num_faces() << " quads, g " << cycles.size() << ", disc quads " << dq << " corner " << cq << " grid " << cut.discs[0].grid_a << "x" << cut.discs[0].grid_b << ": "
                 << a.result->mesh.hexes.size() << " hexes " << a.result->quality.min_scaled_jacobian << " / "
                 << a.result->quality.mean_scaled_jacobian << " pillow " << a.result->stats.pillowed);
  else
    MESSAGE(name << ": " << s.num_faces() << " quads, g " << cycles.size() << ", disc quads " << dq << " corner " << cq << " grid " << cut.discs[0].grid_a << "x" << cut.discs[0].grid_b << ": "
                 << std::string(a.failure->what()).substr(0, 160));
}

}  // namespace

TEST_CASE("handle cut: shapes") {
  run("square torus", build(test::square_torus(16, 2)));
  run("round torus", build(test::round_torus(16, 8)));
  run("box with hole s1", build(test::box_with_hole().surface(1)));
  run("box with hole s2", build(test::box_with_hole().surface(2)));
  run("double torus s2", build(test::double_torus_block().surface(2)));
  run("plate 3 holes s2", build(test::plate_with_three_holes().surface(2)));
}
