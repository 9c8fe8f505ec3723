#pragma once
// Self-crossings of chords removed at the input's density, by diagonal collapses: the
// alternative to §3.1 (surface/cancel.h) for a surface that keeps its density (no refinement),
// where §3.1's split into four quadruples the quads and its long chords are hard to eliminate.
//
// A chord that passes quad q twice crosses itself there: four ends of it leave q, one through
// each side. Removing q and merging two opposite corners of it into one vertex joins those ends
// in two pairs around the other two corners (a "smoothing" of the crossing in knot-diagram
// terms): merging corners a and c joins the two ends beside b and the two beside d. Every other
// crossing of every chord stays as it was, so each collapse removes exactly one self-crossing
// quad of one chord, or more when the smoothing splits the chord into two (the Seifert choice:
// the ends joined are an exit of one pass and the entry of the other, so each of the two loops
// of the chord between its passes through q closes up by itself and their crossings with each
// other are no longer self-crossings). The splitting diagonal is tried first, then the other.
// Collapsing keeps the mesh all quads and of the same genus (one face, one vertex and two edges
// fewer).
//
// A collapse is taken only when the result is still simple and 3-connected (the other two
// corners keep degree >= 3, the merged corners share no other neighbour: checked on the whole
// mesh), no feature line changes (a feature edge bends more than sharp_angle_deg or separates
// face groups, a feature point ends one, and regions are the faces joined across the other
// edges; two feature points are never merged, and a merged vertex that is one keeps its position), and after smoothing the
// two rings of quads around the merged vertex on the input every quad there has all corners
// turning by a sine of at least min_corner_sine about the input's normal. The merged vertex
// of two free corners starts at their midpoint put on the input. Points move only onto the
// input's faces of their region, so the surface stays the input's. A self-crossing whose
// collapses are all refused stays (§3.1 then splits what is left); a refused candidate is tried
// again after a later collapse touches its quad.
//
// Frozen vertices (an interface shared with another region of an assembly): a quad with a frozen
// corner is never collapsed (so merged corners are never frozen) and the smoothing never moves a
// frozen vertex, so every frozen vertex keeps its input position bit for bit and every face made
// only of frozen vertices stays as it was. Its self-crossings stay.
#include <cstddef>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/surface_mesh.h"

namespace hexcycle::surface {

struct CollapseOptions {
  std::string name = "surface";             // names the component in errors
  double sharp_angle_deg = kSharpAngleDeg;  // input edges bending more (or between face groups) are feature lines
  double min_corner_sine = 0.1;             // corners near a collapse, after smoothing, turn at least this much
  int smooth_sweeps = 10;                   // smoothing sweeps over the two rings of quads around each collapse
  std::vector<char> frozen;                 // per vertex (empty: none): never merged nor moved, its quads never collapsed
};

struct CollapseStats {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t self_crossings_before = 0, self_crossings_after = 0;        // quads passed twice by a chord, over all chords
  std::size_t self_intersecting_before = 0, self_intersecting_after = 0;  // chords
  std::size_t collapses = 0;                                              // collapses taken
  std::size_t splitting = 0;                                              // of them, along the diagonal that splits the chord
  std::size_t refused = 0;                                                // candidate collapses tried and refused
  std::size_t frozen_skipped = 0;  // self-crossing quads of the output with a frozen corner (never tried, not in refused)
  std::size_t moved = 0;           // input vertices the smoothing moved (on the input), merged ones included
  double min_corner_sine = 1;      // over all output quads (about the input's normal)
  double seconds = 0;
};

struct CollapseResult {
  SurfaceMesh mesh;  // the input's vertices that remain (numbered by first use in the faces), at their or smoothed positions
  std::vector<VertexId> input_vertex;  // per output vertex: the input vertex it is (a merged vertex: the one kept)
  std::vector<FaceId> input_face;      // per output face: the input face it is (ascending; the collapsed ones are missing)
  CollapseStats stats;
};

// Collapses self-crossing quads of a closed, connected, all-quad, simple, 3-connected surface (of
// any genus) while
// a valid collapse exists (see above). Face groups are kept. Throws MeshingError (stage
// "collapse") on an input that is none of these; std::invalid_argument if options.frozen is
// neither empty nor one entry per vertex; std::logic_error naming the check if the output is not
// simple, 3-connected, of the input's genus, has more self-crossings than the input, a corner sine below both
// the input's smallest and min_corner_sine, a frozen vertex missing or moved, or a face of
// frozen vertices changed.
// O((collapses + refusals) · n) for n quads.
CollapseResult collapse_self_crossings(const SurfaceMesh& input, const CollapseOptions& options = {});

}  // namespace hexcycle::surface
