#pragma once
// Search for a perfect cycle elimination scheme (§2) and the hex complex it builds: chords are
// eliminated one after another, each elimination emitting its sheet of hexahedra, until the
// surface of a single hexahedron remains. Read backwards, the sheets are the shelling of §2.
//
// Choice of the next chord (§1 "Contribution"): every (chord, side) is scored on the current
// embedded surface by
//   score = [one of the chord's neighbouring primal cycles L, R consists of sharp edges]
//         + mean_i cos∠(b_i - a_i, -n_A(a_i)),
// the second term saying how close the contracted edges are to the inward normal of side A
// (n_A(a_i): the mean normal of A's faces at a_i), i.e. how well shaped the sheet's hexes
// would be. An option whose predicted new surface folds back onto itself along the merged
// edges (normals more than 150° apart: the remaining solid would be flat there, as when both
// caps of a thin cylinder are peeled towards the same middle ring) loses 10. An option whose
// sheet would have a hex corner with all four points on the input surface (so fixed) and a
// scaled Jacobian below 0.02 loses 20: no smoothing can repair such a corner. On a part of a §4
// split, an option that leaves an edge inside the disc in a single hex loses 20 as well: if the
// part on the other side did the same, the glued edge would lie in two hexes only, and no
// embedding has that (mesh_component.h checks the glued complex).
// Valence term: an option loses valence_weight times the mean deviation of the edge valences
// it settles from their targets — the A walk's edges leave the surface with one more hex, each
// contracted edge a_i b_i with as many more as A has faces at a_i, the B walk's edges gain one
// (only an overshoot counts there). The target is 4 for an edge inside the solid and, for an
// input edge, its interior dihedral angle over 90° (2 flat, 1 at a right-angled convex edge).
// On a deeply peeled surface the geometry is the initial embedding's guess; valences are exact.
// Scores are compared in steps of 0.05; ties go to the smaller side A (a thinner
// sheet), then to the smallest original chord id. Options are tried in that order and the
// first feasible one is taken; when none is, the search backtracks (bounded depth and count).
//
// Chord identity through contractions: every face of the current surface is a copy of one
// original quad with the same side order (PeelSurface::origin_face), so every current chord
// descends from exactly one original chord. External schemes name original chords by one of
// their edges, given as the two original vertex indices.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/surface_mesh.h"
#include "hex/elimination.h"
#include "hex/hex_mesh.h"

namespace hexcycle::hex {

// The chord through the original surface edge {u, v} (vertex indices of the input surface).
struct ChordRef {
  std::uint32_t u = 0, v = 0;
  auto operator<=>(const ChordRef&) const = default;
};

// An elimination order, earliest first; it need not name every chord. The first `inserted`
// entries may be a refinement's curves in reverse insertion order (Lemma 5, surface/refine.h):
// peeled first, they leave the coarse mesh's connectivity (peel_prefix), which mesh_component
// then meshes on its own when the rest of the order fails — on the coarse mesh's geometry when
// `coarse` is given with the coarse quad of every quad of the surface (`coarse_face`), else on
// the peeled surface's.
struct Scheme {
  std::vector<ChordRef> order;
  std::size_t inserted = 0;
  SurfaceMesh coarse;
  std::vector<std::uint32_t> coarse_face;
};

enum class SchemeMode : std::uint8_t {
  geometric,  // geometry decides; an external scheme is the fallback when that search fails
  external,   // the external order decides (first listed feasible chord), geometry breaks ties
};

// Budget of the combinatorial search (scheme_search.h), the fallback when the geometric search
// and the external order both fail.
struct SearchOptions {
  std::size_t max_states = 20000;    // states expanded in all descents together
  std::size_t max_checks = 1000000;  // feasibility checks (the dominant cost) in all descents
  std::size_t restarts = 12;         // descents after the first
};

struct SchemeOptions {
  SchemeMode mode = SchemeMode::geometric;
  double sharp_angle_deg = kSharpAngleDeg;     // an edge is sharp when its two face normals differ by more
  int max_backtracks = 200;                    // total undone eliminations before giving up
  int max_depth = 16;                          // how many eliminations a backtrack can undo
  int sweeps = 40;                             // Jacobi sweeps of the initial embedding of each sheet
  std::size_t lookahead_max_faces = 20000;     // then retry the geometric search with a lookahead
                                               // (scheme.h) on surfaces up to this size (0: never)
  std::size_t lookahead_max_checks = 1000000;  // the retry gives up after this many feasibility
                                               // checks (its lookaheads' included): a bound on its time
  bool combinatorial = true;                   // last, fall back on the combinatorial search (scheme_search.h)
  double valence_weight = 1;                   // weight of the valence term of the score (0: geometry only)
  std::size_t fixed_vertices = SIZE_MAX;       // surface vertices with a smaller index are fixed points (the
                                               // input surface's), so the pinned-corner penalty applies to them; 0 for a
                                               // surface whose points may all move (the inner copy of a pillow layer),
                                               // a part's count of input vertices after a split (mesh_component.h)
  std::size_t original_vertices = SIZE_MAX;    // surface vertices with this index or above lie inside a
                                               // split's disc (mesh_component.h): an option that leaves an edge with such
                                               // an end in a single hex is taken only as a last resort (scheme.cpp)
  SearchOptions search;
};

struct SchemeStep {
  ChordRef chord;               // the original chord eliminated
  std::uint32_t side_face = 0;  // an original quad whose copy was on side A (got the sheet)
  std::size_t sheet_hexes = 0;  // |A|
  double score = 0;
  bool sharp = false;        // L or R consisted of sharp edges
  bool folds = false;        // predicted to fold the surface (taken as a last resort)
  bool pinned = false;       // a corner with all four points on the input surface is flat or
                             // inverted (taken as a last resort; smoothing cannot repair it)
  bool disc_single = false;  // an edge inside a split's disc ends in a single hex (last resort)
  double alignment = 0;
};

struct SchemeStats {
  double search_seconds = 0;  // scoring, side sizes, feasibility checks, backtracking
  double build_seconds = 0;   // contractions, sheets, initial embedding
  std::size_t eliminations = 0;
  std::size_t backtracks = 0;
  std::size_t feasibility_checks = 0;
  std::size_t options_scored = 0;
  bool external_used = false;       // the external scheme decided the order (mode or fallback)
  bool lookahead_used = false;      // the geometric search with the lookahead succeeded
  bool combinatorial_used = false;  // the combinatorial search's scheme decided the order
};

struct PeelResult {
  HexMesh mesh;                          // points 0..n-1 are the surface's vertices; initial embedding
  std::vector<std::uint32_t> hex_sheet;  // elimination step that emitted each hex (last: the final cube)
  std::vector<SchemeStep> steps;
  SchemeStats stats;
};

// The original chord through an edge, for external schemes; nullopt if {u, v} is not an edge.
// O(degree).
std::optional<std::uint32_t> chord_of_edge(const SurfaceMesh& surface, const ChordSet& chords, ChordRef ref);

// Rank of every chord of `chords` in `scheme`: the position of its first entry, or
// scheme.order.size() for a chord the scheme does not name. Throws std::invalid_argument naming
// the entry that is not an edge of `surface`. O(entries · degree + chords).
std::vector<int> scheme_rank(const SurfaceMesh& surface, const ChordSet& chords, const Scheme& scheme);

// The ChordRef naming chord c: its smallest edge (Chord::crossed[0]). O(1).
ChordRef chord_ref(const SurfaceMesh& surface, const Chord& c);

// The first elimination the geometric search would take on `surface` (its score tells whether
// any chord is attractive, §4), or nullopt when no chord is feasible or a chord self-intersects.
// O(options · scoring) + feasibility checks of the options ahead of the first feasible one.
std::optional<SchemeStep> best_first_step(const SurfaceMesh& surface, const SchemeOptions& options);

// Finds a perfect elimination scheme of a closed all-quad genus-0 surface whose chords are
// simple, building the hex complex on the way. Precondition: the surface is simple and
// 3-connected (as run_job checks). Throws MeshingError(component, Stage::hex_scheme, …) when no
// scheme is found within the budget, naming every chord of the dead end and why each side is
// blocked; std::invalid_argument when an external ChordRef is not an edge of the surface.
// O(eliminations · (n + options' feasibility checks)) plus backtracking.
PeelResult peel(const SurfaceMesh& surface, const SchemeOptions& options, const std::optional<Scheme>& external,
                const std::string& component);

// Lemma 5, first part: eliminates exactly the chords named by the first `count` entries of
// `order` (count different chords), the earliest listed feasible one first, geometry choosing the
// side and breaking ties (as SchemeMode::external), with backtracking; no other chord is
// eliminated. For a refinement's inserted curves in reverse insertion order (surface/refine.h)
// the rest has the coarse mesh's connectivity, and any hex complex of it completes the sheets.
// Throws MeshingError(component, Stage::hex_scheme, …) when the prefix cannot be eliminated within the
// budget, std::invalid_argument when an entry is not an edge or the entries repeat a chord.
// O(count · (n + options' feasibility checks)) plus backtracking.
struct PrefixPeel {
  PeelResult complex;  // the prefix's sheets (no final cube); steps name the surface's vertices
  PeelSurface rest;    // the surface left; rest.global: its points in complex.mesh
};
PrefixPeel peel_prefix(const SurfaceMesh& surface, const SchemeOptions& options, const Scheme& order, std::size_t count,
                       const std::string& component);

}  // namespace hexcycle::hex
