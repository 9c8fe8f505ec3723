#pragma once
// A coarse mesh coarsened by chord collapses before the refinement (ours, not in the paper).
// A refinement only adds points, so where the coarse mesh is already about as fine as the
// density asks (the split of small sparse triangles near small features: 3 quads per triangle,
// sides halved, spokes of about 0.29 × a side), its edges stay short.
//
// Collapsing a chord removes its quads and contracts each edge it crosses (its rungs) to one
// point, so the two sides of each of its quads become one edge. Every other chord loses the
// quads where it crossed the collapsed one and keeps its other crossings, so all chords stay
// simple; a simple chord has k quads and k rungs and removing it keeps the Euler
// characteristic (k vertices, 2k edges and k faces fewer).
//
// Feature lines are kept: a vertex is a corner (one feature edge, three or more, or two that
// do not run on straight), on a line (two in a straight line) or free. Each set of rung ends
// merged into one point holds at most one corner, and its corner and line vertices are joined
// by rungs that are feature edges (so they lie on one straight piece of line); the point is the
// corner, else the mean of its line vertices, else the mean of all. No quad of the chord may
// have feature edges on both sides (that would merge two lines). Regions stay: every other quad
// keeps its region, and a side that was a feature edge stays one.
//
// A collapse is taken when the result is simple, 3-connected, of genus 0, has only simple
// chords, after smoothing on the input the two rings of quads around the merged points turn by
// a corner sine of at least min_corner_sine (or the input's smallest), and it lowers the
// predicted fit: the mean, weighted by segment count, over coarse edges of
// |log(length / (n · target))| with the best n >= 1 for each edge (what a refinement could
// reach at most; a refinement cannot lengthen an edge). Candidates are the chords whose rungs'
// geometric mean length is below max_ratio × the target, shortest first.
#include <cstddef>
#include <string>

#include "core/surface_mesh.h"
#include "surface/density.h"
#include "surface/project.h"
#include "surface/sparsify.h"

namespace hexcycle::surface {

struct CoarsenOptions {
  std::string name = "surface";   // names the component in errors
  double max_ratio = 0.8;         // chords with rungs shorter than this × target (geometric mean) are candidates
  double min_corner_sine = 0.3;   // quads near a collapse, after smoothing, turn at least this much at each corner
  double straight_deg = 5;        // two feature edges at a vertex bending by more make it a corner
  int smooth_sweeps = 10;         // smoothing sweeps over the two rings of quads around each collapse
  std::size_t max_trials = 4000;  // collapses tried at most (each O(n) for n quads) ...
  double max_work = 5e5;          // ... and at most max_work / n of them (a bound on the time)
};

struct CoarsenStats {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t chords_before = 0, chords_after = 0;
  std::size_t collapses = 0;  // chords collapsed
  std::size_t trials = 0;     // collapses tried (taken or refused)
  // Refusals: a feature line would change, the mesh would not stay simple, 3-connected and of
  // genus 0 with simple chords, a corner sine near it would fall below the bound, the predicted
  // fit would not go down.
  std::size_t refused_feature = 0, refused_topology = 0, refused_corner = 0, refused_fit = 0;
  double fit_before = 0, fit_after = 0;  // the predicted fit (above)
  double min_corner_sine = 1;            // over the output quads
  double seconds = 0;
};

struct CoarsenResult {
  SurfaceMesh mesh;     // the input when nothing is collapsed; else its quads in order without the collapsed
                        // ones, vertices numbered by first use; groups kept
  CoarseOnInput where;  // of `mesh`: regions, feature edges, and the vertices still on the input
  CoarsenStats stats;
};

// The predicted fit of a coarse mesh to `field` (above). Precondition: !field.keep. O(n).
double predicted_fit(const SurfaceMesh& m, const DensityField& field);

// Collapses chords of `coarse` (closed, all quads, genus 0, simple, 3-connected, every chord
// simple) lying on sparse's input as `where` says, while a valid collapse lowers the predicted
// fit to `field` (see above). Throws MeshingError (stage "coarsen") on an input that is none of
// these or a `where` of other sizes; std::logic_error naming the check when the output is not
// closed, simple, 3-connected, of genus 0, with simple chords, or predicted to fit worse.
// O(trials · n) for n quads.
CoarsenResult coarsen_chords(const SurfaceMesh& coarse, const CoarseOnInput& where, const SparsifyResult& sparse,
                             const DensityField& field, const CoarsenOptions& options = {});

}  // namespace hexcycle::surface
