// surface_bench: the refinement stage (§3.2) on coarse boxes and cubed spheres refined uniformly to
// about 1e4, 1e5 and 1e6 quads, and on a finer coarse box graded towards a point attractor at a
// corner (background 0.03, 0.005 near the corner, growth 1.1): seconds of the
// model build, the b-matching, the decomposition, the layout and the Lemma 3-4 checks, peak
// memory, the turning cycles and paths laid out, whether the chord-uniform candidate was kept
// (it is laid out, and timed, on the uniform fields whose general layout is not a grid), and
// whether the general layout failed a check and the chord-uniform fallback was used.
// A second table times the sparsification (§3.4) of fine box grids (every point but the corners
// and a few on the edges removed) and cubed spheres (none removed) of about 1e4, 1e5 and 1e6 quads.
// A third one times the surface stage on the Gmsh boss (tests/data/surface/boss_quad.obj)
// refined to 0.2 (its cylinder approximated) and to about 1e4, 1e5 and 1e6 quads: sparsify with approximation, quadrangulate,
// refine, put the points back on the input and smooth them there (surface/project.h). A fourth one times the diagonal collapses
// (surface/collapse.h) of the Gmsh boss kept at its density and of random radial spheres of about 1e3, 1e4 and 3e4 quads. A fifth
// and a sixth time the pairing of triangles (surface/pair.h) and the merging of coplanar triangles into polygons
// (surface/merge.h): cubed spheres and box grids with their quads cut in two, and the boss's sparse triangles. A seventh times
// the chord collapses (surface/coarsen.h): box grids of about 1e3, 1e4 and 1e5 quads coarsened towards 2.5 cells, and the split
// of the boss's sparse triangles at 0.3. An eighth times the remeshing of the boss's sparse triangles at 2.5 × the size
// (surface/remesh.h) at 0.3 and at sizes giving about 1e4 and 1e5 quads once split. Each case runs in its own child process so
// that its peak resident memory is its own.
// --sweep N instead refines N graded instances (boxes, cubed spheres, an O-grid cylinder; one or
// two point/box attractors of random place, size, radius and growth, seeded by the instance
// number) with the fallback off, prints every one whose general layout fails a check (among them
// those with a straight corner on a coarse edge, three corners on it, left after refine's new
// solves against them), counts the instances that needed such solves, and counts the refined quads with a corner that is not
// convex on the surface (scaled Jacobian against the coarse quad's normal <= 0).
//   surface_bench [--max-quads N] [--sweep N [--first S]]

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../tests/graded_instances.h"
#include "../tests/test_meshes.h"
#include "bench_util.h"
#include "core/shapes.h"
#include "core/surface_mesh.h"
#include "io/model.h"
#include "surface/coarsen.h"
#include "surface/collapse.h"
#include "surface/merge.h"
#include "surface/pair.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"
#include "surface/refine.h"
#include "surface/remesh.h"
#include "surface/sparsify.h"

using namespace hexcycle;

namespace {

struct Case {
  std::string name;
  PolyMesh coarse;
  surface::DensityField field;
  std::size_t expected_quads;  // for --max-quads
};

surface::DensityField uniform(double h) { return surface::DensityField::uniform(h); }

void run_case(const Case& c) {
  bench::Stopwatch total;
  PolyMesh p = c.coarse;
  orient_outward(p);
  const SurfaceMesh m = SurfaceMesh::from_poly(p);
  surface::RefineOptions o;
  o.name = c.name;
  const surface::RefineResult r = surface::refine(m, c.field, o);
  const surface::RefineStats& s = r.stats;
  const char* uniform = s.uniform_used      ? "yes"
                        : s.general_fit > 0 ? "no"
                                            : "-";  // "-": not laid out (general_fit is set when it is)
  std::printf("%-22s %6zu %9zu %7zu %6zu %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %9.0f %7s %s\n", c.name.c_str(), s.coarse_quads,
              s.quads, s.turning_cycles, s.paths, s.seconds_model, s.seconds_matching, s.seconds_decomposition, s.seconds_layout,
              s.seconds_checks, total.seconds(), bench::peak_rss_mib(), uniform,
              s.fallback_used ? ("yes (" + s.fallback_reason + ")").c_str() : "no");
  std::fflush(stdout);
}

void run_sparsify_case(const std::string& name, PolyMesh p) {
  bench::Stopwatch total;
  orient_outward(p);
  const SurfaceMesh m = SurfaceMesh::from_poly(p);
  const surface::SparsifyResult r = surface::sparsify(m);
  const surface::SparsifyStats& s = r.stats;
  std::printf("%-22s %9zu %9zu %9zu %9zu %7.2f %8.3f %8.3f %9.0f\n", name.c_str(), s.input_faces, s.triangles_before, s.triangles,
              s.vertices, s.min_angle_deg, s.seconds, total.seconds(), bench::peak_rss_mib());
  std::fflush(stdout);
}

// The surface stage of a sparsified input at size h: sparsify (approximating), quadrangulate,
// refine, put back and smooth, as the pipeline runs it.
void run_approx_case(const std::string& name, const SurfaceMesh& in, double h) {
  bench::Stopwatch total, part;
  surface::SparsifyOptions so;
  so.target_size = [h](const Vec3&, int) { return h; };
  so.tolerance = 0.25;
  const surface::SparsifyResult sp = surface::sparsify(in, so);
  const double sparse_s = part.seconds();
  part = bench::Stopwatch();
  surface::QuadrangulateOptions qo;
  qo.shaped_triangles = true;
  const SurfaceMesh coarse = surface::quadrangulate(sp.mesh, qo).mesh;
  surface::RefineResult r = surface::refine(coarse, uniform(h));
  const double refine_s = part.seconds();
  part = bench::Stopwatch();
  const surface::ProjectStats ps =
      surface::project_refinement(r.mesh, r.coarse_face, coarse, r.subdivisions, surface::split_on_input(coarse, sp), sp, 10);
  std::printf("%-22s %6zu %6zu %7zu %9zu %8.3f %8.3f %9.3f %8.3f %9.0f %5zu/%zu\n", name.c_str(), sp.stats.triangles,
              sp.stats.approximated, coarse.num_faces(), r.mesh.num_faces(), sparse_s, refine_s, part.seconds(), total.seconds(),
              bench::peak_rss_mib(), ps.folded_before, ps.folded_quads);
  std::fflush(stdout);
}

// Refined quads of r with a non-convex corner (on the coarse quad's plane).
std::size_t bad_corners(const SurfaceMesh& coarse, const surface::RefineResult& r) {
  std::size_t bad = 0;
  for (FaceId f : r.mesh.faces()) {
    HalfedgeId g = coarse.halfedge(r.coarse_face[f.idx()]);
    std::array<Vec3, 4> p, q;
    for (std::size_t k = 0; k < 4; ++k, g = coarse.next(g)) p[k] = coarse.position(coarse.from(g));
    const Vec3 normal = cross(p[2] - p[0], p[3] - p[1]);
    HalfedgeId h = r.mesh.halfedge(f);
    for (std::size_t k = 0; k < 4; ++k, h = r.mesh.next(h)) q[k] = r.mesh.position(r.mesh.from(h));
    bool is_bad = false;
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3 a = q[(k + 1) % 4] - q[k], b = q[(k + 3) % 4] - q[k];
      is_bad = is_bad || !(dot(cross(a, b), normal) > 1e-9 * norm(a) * norm(b) * norm(normal));
    }
    bad += is_bad;
  }
  return bad;
}

// Instance `seed` of the sweep: a coarse mesh and a graded field drawn from the seed.
void sweep(int first, int n) {
  const auto meshes = test::graded_meshes();
  std::size_t failed = 0, straight = 0, retried = 0, quads = 0, turning = 0, paths = 0, bad = 0;
  bench::Stopwatch total;
  for (int seed = first; seed < first + n; ++seed) {
    const test::GradedInstance g = test::graded_instance(meshes, static_cast<unsigned>(seed));
    const SurfaceMesh& m = meshes[g.mesh].second;
    const surface::DensityField& f = g.field;
    surface::RefineOptions o;
    o.fallback = false;
    try {
      const surface::RefineResult r = surface::refine(m, f, o);
      quads += r.stats.quads;
      retried += r.stats.straight_retries > 0;
      turning += r.stats.turning_cycles;
      paths += r.stats.paths;
      bad += bad_corners(m, r);
    } catch (const std::exception& e) {
      ++failed;
      straight += std::string(e.what()).find("straight corner") != std::string::npos;
      std::printf("seed %d (%s): %s\n", seed, meshes[g.mesh].first.c_str(), e.what());
    }
  }
  std::printf(
      "sweep: %d instances, %zu failed (%zu of them with a straight corner on a coarse edge), %zu solved again "
      "against a straight corner, %zu quads, %zu turning cycles, %zu paths, %zu quads with a non-convex corner, %.2f s\n",
      n, failed, straight, retried, quads, turning, paths, bad, total.seconds());
}

// Pairing triangles into quads (surface/pair.h): a cubed sphere with its quads cut in two, or
// the sparse triangles of an approximate sparsification at size h.
void run_pair_case(const std::string& name, const SurfaceMesh& tri, const std::vector<char>& feature) {
  const bench::Stopwatch clock;
  const surface::PairOutcome r = surface::pair_triangles(tri, feature);
  const double total = clock.seconds();
  const surface::PairStats& s = r.stats;
  std::printf("%-22s %9zu %7zu %6zu %6zu %6zu %7zu/%-6zu %9zu %9.3f %9.0f %s\n", name.c_str(), s.triangles, s.regions,
              s.midpoints, s.alone, s.lane_edges, s.flips, s.flip_trials, s.quads, total, bench::peak_rss_mib(),
              r.failure.c_str());
  std::fflush(stdout);
}

// Chord collapses (surface/coarsen.h) of a coarse mesh on its input towards size h.
void run_coarsen_case(const std::string& name, const SurfaceMesh& m, const surface::CoarseOnInput& where,
                      const surface::SparsifyResult& sparse, double h) {
  const surface::CoarsenResult r = surface::coarsen_chords(m, where, sparse, uniform(h));
  const surface::CoarsenStats& s = r.stats;
  std::printf("%-22s %9zu %7zu %9zu %7zu %9zu %6.3f %6.3f %9.3f %9.0f\n", name.c_str(), s.quads_before, s.chords_before,
              s.collapses, s.trials, s.quads_after, s.fit_before, s.fit_after, s.seconds, bench::peak_rss_mib());
}

// Merging coplanar triangles into convex polygons (surface/merge.h).
void run_merge_case(const std::string& name, const SurfaceMesh& tri, const std::vector<char>& feature) {
  const bench::Stopwatch clock;
  const surface::MergeResult r = surface::merge_coplanar(tri, feature);
  const double total = clock.seconds();
  std::printf("%-22s %9zu %9zu %9zu %6zu %9zu %9.3f %9.0f%s\n", name.c_str(), r.stats.faces_before, r.stats.merges,
              r.stats.split_back, r.stats.split_rounds, r.stats.polygons, total, bench::peak_rss_mib(),
              r.stats.gave_up ? " gave up" : "");
  std::fflush(stdout);
}

void run_collapse_case(const std::string& name, const SurfaceMesh& m) {
  const bench::Stopwatch clock;
  const surface::CollapseResult r = surface::collapse_self_crossings(m);
  const double total = clock.seconds();
  std::printf("%-22s %9zu %9zu %9zu %6zu %9zu %9.3f %9.0f\n", name.c_str(), r.stats.quads_before, r.stats.self_crossings_before,
              r.stats.collapses, r.stats.self_crossings_after, r.stats.quads_after, total, bench::peak_rss_mib());
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t max_quads = 1000000;
  int sweep_n = 0, sweep_first = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--max-quads") && i + 1 < argc) max_quads = std::stoul(argv[++i]);
    else if (!std::strcmp(argv[i], "--sweep") && i + 1 < argc) sweep_n = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--first") && i + 1 < argc) sweep_first = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: surface_bench [--max-quads N] [--sweep N [--first S]]\n");
      return 2;
    }
  }
  if (sweep_n > 0) {
    sweep(sweep_first, sweep_n);
    return 0;
  }
  std::vector<Case> cases;
  // A 3x3x3 box of side 3 has area 54; a cubed sphere of radius 1 about 4π: quads ≈ area / h².
  for (std::size_t q : {10000u, 100000u, 1000000u}) {
    const double qd = static_cast<double>(q);
    cases.push_back({"box 3^3 uniform ~" + std::to_string(q), box_surface(3, 3, 3, 3, 3, 3), uniform(std::sqrt(54.0 / qd)), q});
    cases.push_back({"sphere n=3 uniform ~" + std::to_string(q), cubed_sphere(3), uniform(std::sqrt(4 * M_PI / qd)), q});
  }
  {
    surface::DensityField f = uniform(0.03);
    surface::Attractor a;
    a.kind = surface::Attractor::Kind::point;
    a.a = {0, 0, 0};  // a corner of the box
    a.radius = 0.1;
    a.size = 0.005;
    a.growth = 1.1;
    f.attractors.push_back(a);
    cases.push_back({"box 12^3 point-graded", box_surface(12, 12, 12, 3, 3, 3), f, 100000});
  }
  std::printf("%-22s %6s %9s %7s %6s %8s %8s %8s %8s %8s %8s %9s %7s %s\n", "case", "coarse", "quads", "turning", "paths",
              "model_s", "match_s", "decomp_s", "layout_s", "checks_s", "total_s", "peak_MiB", "uniform", "fallback");
  for (const Case& c : cases) {
    if (c.expected_quads > max_quads) continue;
    bench::run_in_child(c.name, 22, [&] { run_case(c); });
  }
  std::printf("\n%-22s %9s %9s %9s %9s %7s %8s %8s %9s\n", "sparsify", "faces", "tris_in", "tris_out", "vertices", "min_deg",
              "sparse_s", "total_s", "peak_MiB");
  for (int n : {41, 129, 408}) {
    if (static_cast<std::size_t>(6 * n * n) > max_quads * 11 / 10) continue;
    const std::string box = "box " + std::to_string(n) + "^3 grid";
    bench::run_in_child(box, 22, [&] { run_sparsify_case(box, box_surface(n, n, n)); });
    const std::string sphere = "sphere n=" + std::to_string(n);
    bench::run_in_child(sphere, 22, [&] { run_sparsify_case(sphere, cubed_sphere(n)); });
  }
  std::printf("\n%-22s %6s %6s %7s %9s %8s %8s %9s %8s %9s %s\n", "boss_quad approximate", "tris", "approx", "coarse", "quads",
              "sparse_s", "refine_s", "project_s", "total_s", "peak_MiB", "folded");
  const SurfaceMesh boss = io::load_model_file("boss", std::string(HEXCYCLE_SOURCE_DIR) + "/tests/data/surface/boss_quad.obj", {})
                               .components.at(0)
                               .mesh;
  for (const auto& [h, q] :
       {std::pair{0.2, 500u}, std::pair{0.03, 10000u}, std::pair{0.01, 100000u}, std::pair{0.003, 1000000u}}) {
    if (q > max_quads) continue;
    const std::string name = "boss size " + std::to_string(h).substr(0, 5);
    bench::run_in_child(name, 22, [&] { run_approx_case(name, boss, h); });
  }
  // Diagonal collapses at the input's density (surface/collapse.h): the bundled Gmsh boss and
  // random radial spheres (18 n² quads, chords through edges twice).
  std::printf("\n%-22s %9s %9s %9s %6s %9s %9s %9s\n", "collapse", "quads", "selfx", "collapses", "left", "quads_out", "total_s",
              "peak_MiB");
  bench::run_in_child("boss_quad", 22, [&] { run_collapse_case("boss_quad", boss); });
  for (int n : {8, 24, 40}) {
    if (static_cast<std::size_t>(18 * n * n) > max_quads) continue;
    const std::string name = "radial sphere n=" + std::to_string(n);
    bench::run_in_child(name, 22, [&] { run_collapse_case(name, test::build(test::random_radial_sphere(n, 1))); });
  }
  // The boss's sparse triangles at uniform size h (approximate sparsification).
  const auto sparse_boss = [&](double h) {
    surface::SparsifyOptions so;
    so.target_size = [h](const Vec3&, int) { return h; };
    so.tolerance = 0.25;
    return surface::sparsify(boss, so);
  };
  std::printf("\n%-22s %9s %7s %6s %6s %6s %14s %9s %9s %9s\n", "pair", "triangles", "regions", "mids", "alone", "lanes",
              "flips/trials", "quads", "total_s", "peak_MiB");
  for (int n : {41, 129, 408}) {
    if (static_cast<std::size_t>(6 * n * n) > max_quads * 11 / 10) continue;
    const std::string name = "cut sphere n=" + std::to_string(n);
    bench::run_in_child(name, 22, [&] { run_pair_case(name, SurfaceMesh::from_poly(test::cut_quads(cubed_sphere(n))), {}); });
  }
  for (const auto& [h, q] : {std::pair{0.03, 10000u}, std::pair{0.01, 100000u}}) {
    if (q > max_quads) continue;
    const std::string name = "boss sparse " + std::to_string(h).substr(0, 4);
    bench::run_in_child(name, 22, [&] {
      const surface::SparsifyResult sp = sparse_boss(h);
      run_pair_case(name, sp.mesh, sp.feature_edge);
    });
  }
  std::printf("\n%-22s %9s %9s %9s %6s %9s %9s %9s\n", "merge", "triangles", "merges", "split_bk", "rounds", "polygons",
              "total_s", "peak_MiB");
  for (int n : {41, 129, 408}) {
    if (static_cast<std::size_t>(6 * n * n) > max_quads * 11 / 10) continue;
    const std::string box = "cut box n=" + std::to_string(n), sphere = "cut sphere n=" + std::to_string(n);
    bench::run_in_child(box, 22,
                        [&] { run_merge_case(box, SurfaceMesh::from_poly(test::cut_quads(box_surface(n, n, n), true)), {}); });
    bench::run_in_child(sphere, 22,
                        [&] { run_merge_case(sphere, SurfaceMesh::from_poly(test::cut_quads(cubed_sphere(n))), {}); });
  }
  for (const auto& [h, q] : {std::pair{0.03, 10000u}, std::pair{0.01, 100000u}}) {
    if (q > max_quads) continue;
    const std::string name = "boss sparse " + std::to_string(h).substr(0, 4);
    bench::run_in_child(name, 22, [&] {
      const surface::SparsifyResult sp = sparse_boss(h);
      run_merge_case(name, sp.mesh, sp.feature_edge);
    });
  }
  std::printf("\n%-22s %9s %7s %9s %7s %9s %6s %6s %9s %9s\n", "coarsen", "quads", "chords", "collapses", "trials", "quads_out",
              "fit", "fit_out", "total_s", "peak_MiB");
  for (int n : {13, 41, 129}) {
    if (static_cast<std::size_t>(6 * n * n) > max_quads * 11 / 10) continue;
    const std::string name = "box n=" + std::to_string(n);
    bench::run_in_child(name, 22, [&] {
      const SurfaceMesh m = SurfaceMesh::from_poly(box_surface(n, n, n));
      std::vector<std::uint32_t> region;
      for (FaceId f : m.faces()) region.push_back(static_cast<std::uint32_t>(m.group(f)));
      const surface::SelfInput self = surface::self_input(m, region);
      run_coarsen_case(name, m, self.where, self.sparse, 2.5 / n);
    });
  }
  bench::run_in_child("boss split 0.3", 22, [&] {
    const surface::SparsifyResult sp = sparse_boss(0.3);
    surface::QuadrangulateOptions qo;
    qo.shaped_triangles = true;
    const SurfaceMesh split = surface::quadrangulate(sp.mesh, qo).mesh;
    run_coarsen_case("boss split 0.3", split, surface::split_on_input(split, sp), sp, 0.3);
  });
  std::printf("\n%-22s %9s %9s %7s %7s %9s %7s %9s %9s\n", "remesh 2.5", "tris", "tris_out", "splits", "collapse", "flips",
              "min_deg", "total_s", "peak_MiB");
  for (const auto& [h, q] : {std::pair{0.3, 0u}, std::pair{0.03, 10000u}, std::pair{0.01, 100000u}}) {
    if (q > max_quads) continue;
    const std::string name = "boss sparse " + std::to_string(h).substr(0, 4);
    bench::run_in_child(name, 22, [&] {
      surface::SparsifyResult sp = sparse_boss(h);
      surface::RemeshOptions ro;
      ro.length = 2.5;
      const surface::RemeshStats st = surface::remesh_sparse(
          sp, [h = h](const Vec3&, int) { return h; }, ro);
      std::printf("%-22s %9zu %9zu %7zu %7zu %9zu %7.1f %9.3f %9.0f\n", name.c_str(), st.triangles_before, st.triangles,
                  st.splits, st.collapses, st.flips, st.min_angle_deg, st.seconds, bench::peak_rss_mib());
    });
  }
  return 0;
}
