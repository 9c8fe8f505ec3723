#pragma once
// hex::mesh_attempt: one attempt at the hexahedral mesh of a closed genus-0 quad component —
// scheme search and sheets (scheme.h), combinatorial checks (complex.h), smoothing with the
// boundary fixed (embed.h / smooth.h) and quality (quality.h).
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/surface_mesh.h"
#include "hex/embed.h"
#include "hex/handle_cut.h"
#include "hex/hex_mesh.h"
#include "hex/quality.h"
#include "hex/scheme.h"
#include "hex/split.h"

namespace hexcycle::hex {

// A pillow layer (one hexahedron per input quad between the surface and an inner copy of it)
// frees the first sheets from the input surface: without it, a sheet whose side walls are
// almost coplanar with its outer faces has corners with all four points on the surface (fixed),
// which no smoothing can repair (scheme.h, "pinned"). The inner copy has the surface's
// connectivity, so any complex of the surface bounds it too: a complex glued from §4 split parts
// is reused as it is (its points on the copy's positions); otherwise the copy is searched again
// with the order found for the surface as its fallback (the split parts' orders name their own
// chords, which is why a split complex is reused rather than re-searched).
enum class PillowMode : std::uint8_t {
  automatic,  // when the scheme has pinned sheets, or smoothing without it leaves inverted hexes;
              // and tried when the smallest scaled Jacobian without it is below pillow_retry_sj,
              // the mesh with the larger one kept
  always,
  never,
};
const char* to_string(PillowMode m);

// §4: a component where no chord is attractive is split along a separating cycle (split.h).
enum class SplitMode : std::uint8_t {
  automatic,  // when the best first elimination scores below attractive_score or is pinned
  never,
};

struct HexOptions {
  std::string component = "component";  // names the component in MeshingError
  SchemeOptions scheme;
  EmbedOptions embed;
  bool validate = true;  // run validate_hex_complex on the result (a failure is our bug)
  int group = 0;         // hex_group of every hex
  PillowMode pillow = PillowMode::automatic;
  double pillow_depth = 0.3;     // inner copy's offset, in mean lengths of the vertex's edges
  double pillow_retry_sj = 0.1;  // automatic: see PillowMode (0: never for quality)
  SplitMode split = SplitMode::automatic;
  double attractive_score = 0.5;     // a first elimination scoring this (scheme.h) needs no split
  int max_split_depth = 3;           // splits of splits (up to 2^depth parts)
  std::size_t min_split_faces = 48;  // smaller surfaces are peeled whole
  int split_candidates = 3;          // top-level separators tried, cheapest first, until one gives two parts
                                     // with schemes (one below the top)
  SplitOptions split_options;
  // A solid with handles: the surface meshed is glue->ball, and every complex is glued into the
  // solid (glue_ball_mesh) before it is checked against glue->solid (Euler characteristic 1 − g)
  // and smoothed with only the solid's surface fixed, so the disc points move freely. The
  // caller keeps *glue alive.
  const HandleCut* glue = nullptr;
  bool lemma5_first = false;  // with a refinement's inserted curves (Scheme::inserted): the Lemma 5
                              // complex before any other attempt (the pipeline's retry when the first
                              // attempt fails, pipeline/hex_stage.h)
};

struct HexStats {
  double search_seconds = 0, build_seconds = 0, check_seconds = 0, smooth_seconds = 0;
  std::size_t eliminations = 0, backtracks = 0, feasibility_checks = 0;
  std::size_t hexes = 0, points = 0, interior_points = 0;
  bool external_scheme_used = false;
  bool combinatorial_search_used = false;  // the combinatorial search (scheme_search.h) gave the order
  std::size_t splits = 0;                  // §4 splits (each makes two parts of one surface)
  std::size_t splits_rejected = 0;         // splits given up because the glued parts left an interior edge in
                                           // fewer than three hexes (complex.h, find_thin_interior_edge)
  double split_seconds = 0;                // attractiveness tests, separators and disc meshes
  bool pillowed = false;                   // a pillow layer was inserted (sheet 0 of hex_sheet)
  std::string pillow_reason;
  std::string pillow_tried;           // automatic: a pillow layer tried for quality and not kept, and why
  double pillow_retry_min_sj = 0;     // the smallest scaled Jacobian without the pillow when it was tried for quality
  bool pillow_reused_split = false;   // the pillow's inner copy took the glued complex (split parts, Lemma 5; no new search)
  bool lemma5_glued = false;          // the refinement's curves were peeled in reverse insertion order and a complex of
                                      // the coarse surface left glued on (Scheme::inserted)
  bool lemma5_coarse_failed = false;  // the coarse mesh (Scheme::coarse) found no complex: the Lemma 5 way
                                      // is not tried again in this attempt, nor in a retry
  SmoothResult smoothing;
  SmoothResult floor;  // raise_smallest on the kept mesh (pipeline/hex_stage.h); default when not run
};

struct MeshComponentResult {
  HexMesh mesh;  // points 0..n-1 are the surface's vertices, exactly (HexOptions::glue: the solid's)
  HexStats stats;
  QualitySummary quality;
  std::vector<SchemeStep> scheme;        // the eliminations, in order (per part after a split); chord
                                         // refs below the surface's vertex count name its vertices, the
                                         // others hex-mesh points (disc vertices of a split)
  std::vector<std::uint32_t> hex_sheet;  // elimination step of each hex (the last one: the final cube)
};

// The inner copy of a pillow layer: the same mesh with every vertex moved inward along its
// area-weighted normal by `depth` times the mean length of its edges. O(n).
SurfaceMesh pillow_inner_surface(const SurfaceMesh& surface, double depth);

// Lemma 5 with any complex of the coarse mesh (Scheme::inserted): the refinement's curves are
// peeled in reverse insertion order (peel_prefix), the coarse surface left is meshed as a
// component of its own (§4 splits and every search, as options allow) and its complex glued on,
// checked against `refined` (validate_hex_complex). The proof of Lemma 5 needs of the coarse
// complex only that it exists, so this meshes whenever the coarse mesh does, also when the coarse
// complex comes from split parts (whose orders are not schemes of the refinement). build_complex
// takes this way when the geometric peel fails, before its splits and the combinatorial search.
// nullopt (logged at debug) when the prefix or the coarse surface fails, or the glued complex
// has an interior edge in fewer than three hexes. The stats are added to `stats`;
// std::invalid_argument when order.inserted is 0. O(peel) on both parts.
std::optional<PeelResult> lemma5_complex(const SurfaceMesh& refined, const HexOptions& options, const Scheme& order,
                                         HexStats& stats);

// One attempt at meshing a closed all-quad genus-0 surface that is simple and 3-connected (the
// pipeline checks that): the complex with the §4 splits options.split allows (build_complex's
// ladder), the pillow layer as PillowMode says, smoothing with the boundary fixed and quality.
// The alternatives across attempts (other valence weights, the Lemma 5 complex first, no splits)
// are the pipeline's (pipeline/hex_stage.h).
struct MeshAttempt {
  std::optional<MeshComponentResult> result;
  std::optional<MeshingError> failure;  // when there is no result: a chord self-intersects ("needs the
                                        // surface stage"), no elimination scheme is found (naming the
                                        // blocked chords), or hexes stay inverted after smoothing
                                        // (naming the worst)
  std::size_t splits = 0;               // §4 splits made (also when it failed after the complex was built)
  bool lemma5_glued = false;            // the complex came from the Lemma 5 way (HexStats::lemma5_glued)
  bool lemma5_coarse_failed = false;    // HexStats::lemma5_coarse_failed, also when it failed
};

// Throws std::invalid_argument for a bad external scheme; std::logic_error if a combinatorial
// check fails (a bug). O(peel) + O(smoother) + O(hexes log hexes).
MeshAttempt mesh_attempt(const SurfaceMesh& surface, const HexOptions& options, const std::optional<Scheme>& external);

}  // namespace hexcycle::hex
