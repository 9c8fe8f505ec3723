#include "pipeline/surface_stage.h"

#include <functional>
#include <limits>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "core/progress.h"
#include "core/topology.h"
#include "pipeline/coarse_candidates.h"
#include "surface/cancel.h"
#include "surface/collapse.h"
#include "surface/merge.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"
#include "surface/refine.h"
#include "surface/regions.h"
#include "surface/remesh.h"
#include "surface/sparsify.h"

namespace hexcycle::pipeline {

namespace {

// The split's coarse mesh and refinement (without its mesh), for its Lemma 5 scheme: the
// combinatorial search on the coarse mesh is the dearest step of a pass, and only the pass that
// is kept, when no candidate replaced its split, needs it (lemma5_of_split).
struct SplitScheme {
  SurfaceMesh coarse;
  surface::RefineResult rr;
};

// One pass of the stage.
struct Pass {
  SurfaceMesh mesh;
  std::optional<hex::Scheme> lemma5;
  std::optional<SplitScheme> split_scheme;  // set when lemma5 is needed and still to be searched
  SurfaceReport report;
  std::optional<Failure> failure;
};

// The Lemma 5 scheme of a pass whose split was kept (searched now, see SplitScheme). O(search).
void lemma5_of_split(Pass& p, const SchemeNeeds& needs, const std::string& name) {
  if (!p.split_scheme) return;
  CoarseSchemeReport cs;
  p.lemma5 = lemma5_scheme(p.split_scheme->coarse, p.split_scheme->rr, needs.search, name, &cs);
  p.report.coarse_scheme = cs;
  p.split_scheme.reset();
}

// What a pass's steps share.
struct PassInput {
  const SurfaceMesh& input;
  bool quads;  // the input is all quads
  const surface::DensityField& field;
  const SurfaceOptions& options;
  const SchemeNeeds& needs;
  const std::string& name;
};

// The coarse meshes tried after the split's refinement, in order; each replaces what the pass
// has when it fits the density better (under its own rule, below).
enum class Candidate : std::uint8_t { merged, paired, coarsened };
constexpr Candidate kCandidateLadder[] = {Candidate::merged, Candidate::paired, Candidate::coarsened};

// A pass after its refinement: what the candidates are made from and compared with.
struct Refined {
  Pass& p;
  const PassInput& in;
  const SurfaceMesh* triangles;           // the sparse triangles, when sparsified
  const surface::SparsifyResult* sparse;  // an approximate sparsification's data
  const SurfaceMesh* split;               // the split of the sparse triangles (for coarsening it)
  CandidateContext ctx;

  // A candidate replaces the refinement: its surface, its Lemma 5 scheme (reported in its
  // `entry`) and its fit.
  void take(CoarseCandidate& cand, const CandidateReport& entry) {
    p.mesh = std::move(cand.rr.mesh);
    if (in.needs.lemma5) {
      p.lemma5 = std::move(cand.lemma5);
      p.split_scheme.reset();
      p.report.coarse_scheme = entry.coarse_scheme;
    }
    p.report.fit = cand.fit;
  }
};

// The sparse triangles merged into polygons before the split (surface/merge.h): used when a merge
// is left and its edges fit the density at least 5 % better.
void try_merged(Refined& at) {
  if (!at.triangles || !at.in.options.merge) return;
  SurfaceReport& r = at.p.report;
  surface::MergeOptions mo;
  mo.plane_angle_deg = at.in.options.plane_angle;
  const surface::MergeResult mr =
      surface::merge_coplanar(*at.triangles, at.sparse ? at.sparse->feature_edge : std::vector<char>{}, mo);
  MergeReport mj;
  mj.stats = mr.stats;
  if (mr.stats.merges == 0) {
    mj.candidate.unused = "no merge keeps every chord simple";
  } else {
    const double split_fit = r.fit->mean_abs_log;
    // A gain of less than 5 % is not worth a coarse mesh with no theorem behind its scheme search.
    std::optional<CoarseCandidate> m2 = refine_merged(mr, *at.triangles, at.sparse, at.ctx, kClearGain * split_fit, mj.candidate);
    if (m2) {
      spdlog::info(
          "{}: merged {} sparse triangles into {} polygons ({} split back), refined to {} quads: mean "
          "|log(length / target)| {:.3f} against {:.3f} unmerged",
          at.in.name, at.triangles->num_faces(), mr.stats.polygons, mr.stats.split_back, m2->rr.mesh.num_faces(),
          m2->fit.mean_abs_log, split_fit);
      mj.used = true;
      mj.unmerged_fit = split_fit;
      at.take(*m2, mj.candidate);
    }
  }
  r.merge = std::move(mj);
}

// The sparse triangles paired instead of split (surface/pair.h): used when its edges fit the
// density better (CoarseMode::automatic) or whenever it works (CoarseMode::pair).
void try_paired(Refined& at) {
  if (!at.triangles || at.in.options.coarse == CoarseMode::split) return;
  SurfaceReport& r = at.p.report;
  const bool merged_used = r.merge && r.merge->used;
  PairReport pr;
  std::optional<CoarseCandidate> paired;
  const double split_fit = r.fit->mean_abs_log;
  const double to_beat = at.in.options.coarse == CoarseMode::pair ? std::numeric_limits<double>::infinity() : split_fit;
  try {
    paired = refine_paired(*at.triangles, at.sparse, at.ctx, at.in.options.sharp_angle, to_beat, pr);
  } catch (const MeshingError& e) {
    pr.candidate.unused = e.what();
  }
  CoarseChoiceReport choice;
  choice.split_fit = merged_used ? *r.merge->unmerged_fit : split_fit;
  if (merged_used) choice.merged_fit = split_fit;
  if (paired) choice.pair_fit = paired->fit.mean_abs_log;
  choice.used = paired ? CoarseChoice::pair : merged_used ? CoarseChoice::merged : CoarseChoice::split;
  if (paired && merged_used) {
    r.merge->used = false;
    r.merge->candidate.unused = "the pairs fit better";
  }
  if (paired) {
    spdlog::info(
        "{}: paired {} triangles into {} quads ({} alone), refined to {} quads: mean |log(length / target)| "
        "{:.3f} against {:.3f} split",
        at.in.name, pr.stats->triangles, pr.stats->quads, pr.stats->alone, paired->rr.mesh.num_faces(), paired->fit.mean_abs_log,
        split_fit);
    at.take(*paired, pr.candidate);
  } else {
    spdlog::debug("{}: the paired triangles are not used ({})", at.in.name,
                  pr.candidate.unused.empty() ? "the split fits better" : pr.candidate.unused);
  }
  r.coarse = choice;
  r.pair = std::move(pr);
}

// Edges still short (median length / target below 0.8): the split coarsened by chord collapses
// (surface/coarsen.h), used when it fits the density at least 5 % better than what was chosen and
// its smallest corner sine stays at least kSineKept × that one's.
void try_coarsened(Refined& at) {
  SurfaceReport& r = at.p.report;
  if (!at.split || !(r.fit->median < 0.8)) return;
  CoarsenReport cj;
  std::optional<CoarseCandidate> coarsened;
  const double fit = r.fit->mean_abs_log;
  try {
    coarsened = refine_coarsened(*at.split, *at.sparse, at.ctx, kClearGain * fit, cj);
  } catch (const MeshingError& e) {
    cj.candidate.unused = e.what();
  }
  if (coarsened) {
    // Fewer, larger coarse quads can turn sharper: the same guard as the other passes.
    const double sine = min_corner_sine(coarsened->rr.mesh), current = min_corner_sine(at.p.mesh);
    cj.refined_min_corner_sine = sine;
    cj.replaced_min_corner_sine = current;
    if (sine < kSineKept * current) {
      cj.candidate.unused = "its smallest corner sine is lower";
      coarsened.reset();
    }
  }
  cj.used = coarsened.has_value();
  if (coarsened) {
    spdlog::info(
        "{}: coarsened the split by {} chord collapses ({} -> {} coarse quads), refined to {} quads: mean "
        "|log(length / target)| {:.3f} against {:.3f}",
        at.in.name, cj.stats->collapses, cj.stats->quads_before, cj.stats->quads_after, coarsened->rr.mesh.num_faces(),
        coarsened->fit.mean_abs_log, fit);
    cj.replaced_fit = fit;
    at.take(*coarsened, cj.candidate);
    if (r.coarse) r.coarse->used = CoarseChoice::coarsened;
    if (r.merge && r.merge->used) {
      r.merge->used = false;
      r.merge->candidate.unused = "the coarsened split fits better";
    }
  }
  r.coarsen = std::move(cj);
}

// The steps of a pass into p, sparsifying approximately or not. Returns false when the
// approximation folded a quad as the refinement was put back on the input (why in *refused):
// the pass is then repeated exactly. Throws MeshingError from the stages it runs.
bool run_steps(Pass& p, const PassInput& in, bool approximate, std::string& refused) {
  const SurfaceOptions& so = in.options;
  const surface::DensityField& field = in.field;
  const std::string& name = in.name;
  SurfaceReport& r = p.report;
  SurfaceMesh& mesh = p.mesh;
  mesh = in.input;
  // §3.4: with a refinement coming, coplanar faces may be merged first (surface/sparsify.h).
  // "auto" does so for a quad input with self-intersecting chords when the quadrangulated
  // sparsified mesh is smaller than the cancelled input, and for an input with other faces
  // when it is smaller than the input quadrangulated.
  std::optional<surface::SparsifyResult> sparse;  // an approximate sparsification's data, for putting back
  bool sparsify = false;
  std::optional<SurfaceMesh> triangles;            // the sparse triangles, for pairing them (surface/pair.h)
  std::optional<surface::CancelResult> cancelled;  // auto's comparison, reused when it keeps the input
  const auto candidate = [&] { return !in.quads || compute_chords(in.input).self_intersecting() > 0; };
  if (!field.keep && (so.sparsify == SparsifyMode::always || (so.sparsify == SparsifyMode::automatic && candidate()))) {
    surface::SparsifyOptions sp;
    sp.name = name;
    sp.plane_angle_deg = so.plane_angle;
    sp.min_angle_deg = so.sparsify_min_angle;
    if (approximate) {
      sp.target_size = [&field](const Vec3& q, int g) { return field.size_at(q, g); };
      sp.tolerance = so.sparsify_tolerance;
      sp.max_edge = so.sparsify_max_edge;
      sp.sharp_angle_deg = so.sharp_angle;
    }
    progress::step(name + ": surface: sparsify");
    surface::SparsifyResult sr = surface::sparsify(mesh, sp);
    if (approximate && so.remesh > 0) {
      // The sparse triangles remeshed at a length made for the size (surface/remesh.h).
      surface::RemeshOptions ro;
      ro.name = name;
      ro.length = so.remesh;
      ro.tolerance = so.sparsify_tolerance;
      const surface::RemeshStats rs = surface::remesh_sparse(sr, sp.target_size, ro);
      r.remesh = RemeshReport{ro.length, rs};
      sr.stats.triangles = rs.triangles;
      sr.stats.vertices = rs.vertices;
      sr.stats.min_angle_deg = rs.min_angle_deg;
    }
    const std::size_t sparse_quads = 3 * sr.stats.triangles;
    std::size_t other_quads = 0;
    if (so.sparsify == SparsifyMode::always) {
      sparsify = true;
    } else if (!in.quads) {
      for (FaceId f : mesh.faces()) other_quads += mesh.valence(f);  // quadrangulate: one quad per corner
      sparsify = sparse_quads < other_quads;
    } else if (genus(mesh) > 0) {
      sparsify = true;  // §3.1, the alternative, works on balls only
    } else {
      surface::CancelOptions co;
      co.name = name;
      cancelled = surface::cancel_self_intersections(mesh, co);
      other_quads = cancelled->stats.quads_after;
      sparsify = sparse_quads < other_quads;
      if (sparsify) cancelled.reset();
    }
    r.sparsify = SparsifyReport{sparsify, sr.stats, sparse_quads, other_quads, refused};
    if (sparsify) {
      spdlog::info(
          "{}: sparsified {} faces to {} triangles ({} of {} vertices kept, {} removals moved the surface by "
          "at most {:.3g}, smallest angle {:.1f} deg)",
          name, sr.stats.input_faces, sr.stats.triangles, sr.stats.vertices, sr.stats.input_vertices, sr.stats.approximated,
          sr.stats.max_deviation, sr.stats.min_angle_deg);
      mesh = sr.mesh;
      triangles = sr.mesh;
      if (approximate) sparse = std::move(sr);
    } else {
      spdlog::info("{}: not sparsified: {} coarse quads, {} without", name, sparse_quads, other_quads);
    }
  }
  if (!in.quads || sparsify) {
    surface::QuadrangulateOptions qo;
    qo.name = name;
    qo.shaped_triangles = sparsify;  // its triangles can be long: spokes to the circumcentre keep right angles
    surface::QuadrangulateResult q = surface::quadrangulate(mesh, qo);
    r.quadrangulate = q.stats;
    if (!in.quads) r.chords_before = chord_counts(q.mesh);  // a quad input's own chords stay the "before"
    mesh = std::move(q.mesh);
  }
  bool collapsed = false;
  if (field.keep && in.quads && so.cancel != CancelMode::split && compute_chords(mesh).self_intersecting() > 0) {
    // Kept at its density, a quad surface loses its self-crossings by diagonal collapses
    // (surface/collapse.h); §3.1 below doubles the chords that still cross themselves.
    surface::CollapseOptions lo;
    lo.name = name;
    lo.sharp_angle_deg = so.sharp_angle;
    progress::step(name + ": surface: diagonal collapses");
    surface::CollapseResult col = surface::collapse_self_crossings(mesh, lo);
    const surface::CollapseStats& cs = col.stats;
    r.collapse = cs;
    spdlog::info("{}: {} diagonal collapses removed {} of {} self-crossings ({} -> {} quads)", name, cs.collapses,
                 cs.self_crossings_before - cs.self_crossings_after, cs.self_crossings_before, cs.quads_before, cs.quads_after);
    mesh = std::move(col.mesh);
    collapsed = true;
    if (cs.self_crossings_after > 0 && genus(mesh) > 0) {
      throw MeshingError(
          name, Stage::cancel,
          "at its own density a solid with handles needs simple chords: " + std::to_string(cs.self_crossings_after) + " of " +
              std::to_string(cs.self_crossings_before) + " self-crossings are left after " + std::to_string(cs.collapses) +
              " diagonal collapses, and §3.1 cancels them only on balls; a density (--size, "
              "--input-density) sparsifies and refines the surface instead");
    }
  }
  surface::CancelOptions co;
  co.name = name;
  // After collapses, §3.1 doubles only the chords still crossing themselves ("collapse"), or splits all ("collapse_split").
  co.only_self_intersecting = collapsed && so.cancel == CancelMode::collapse;
  progress::step(name + ": surface: cancel");
  surface::CancelResult cr = cancelled ? std::move(*cancelled) : surface::cancel_self_intersections(mesh, co);
  r.cancel = CancelReport{cr.stats, co.only_self_intersecting};
  if (cr.stats.split) {
    spdlog::info("{}: cancelled {} self-crossings ({} -> {} quads)", name, cr.stats.crossings_cancelled, cr.stats.quads_before,
                 cr.stats.quads_after);
    // A quadrangulated triangle mesh has simple chords (one around each triangle vertex).
    if (sparse) throw std::logic_error("pipeline invariant 'a sparsified coarse mesh has simple chords' broken");
  }
  mesh = std::move(cr.mesh);
  if (field.keep) {
    // Said before the search, which can take many minutes to fail on such a surface.
    if (cr.stats.split && in.needs.lemma5) {
      spdlog::warn(
          "{}: kept at its own density, the split surface has no Lemma 5 scheme, so the hex stage's search may "
          "fail; a refinement (--size or --input-density) has one",
          name);
    }
    return true;
  }
  progress::step(name + ": surface: refine");
  surface::RefineResult rr = surface::refine(mesh, field, refine_options(so, name));
  r.refine = RefineReport{rr.stats, so.uniform};
  if (sparse) {
    // The refined points on the approximate coarse surface go back onto the input, by region,
    // and are smoothed on it.
    const surface::ProjectStats ps = surface::project_refinement(
        rr.mesh, rr.coarse_face, mesh, rr.subdivisions, surface::split_on_input(mesh, *sparse), *sparse, so.smooth_sweeps);
    r.project = ps;
    // Quads the layout made non-convex on the coarse surface are there without it too; a
    // fold that putting back adds is refused.
    if (ps.folded_quads > ps.folded_before) {
      refused = "refined quads folded when put back on the input: " + std::to_string(ps.folded_quads) + " (" +
                std::to_string(ps.folded_before) + " before)";
      spdlog::warn("{}: the approximate sparsification is not used: {}; sparsifying exactly", name, refused);
      return false;
    }
  }
  // The split of the sparse triangles, kept for coarsening it by chord collapses below.
  std::optional<SurfaceMesh> split_coarse;
  if (in.needs.lemma5) p.split_scheme = SplitScheme{mesh, {}};
  if (sparse && so.coarsen) split_coarse = std::move(mesh);
  mesh = std::move(rr.mesh);
  if (p.split_scheme) p.split_scheme->rr = std::move(rr);
  r.fit = length_fit(mesh, field);
  Refined refined{p,
                  in,
                  triangles ? &*triangles : nullptr,
                  sparse ? &*sparse : nullptr,
                  split_coarse ? &*split_coarse : nullptr,
                  {field, so, in.needs.search, name}};
  for (const Candidate c : kCandidateLadder) {
    switch (c) {
      case Candidate::merged: try_merged(refined); break;
      case Candidate::paired: try_paired(refined); break;
      case Candidate::coarsened: try_coarsened(refined); break;
    }
  }
  return true;
}

// A pass: the approximate sparsification (when the tolerance allows one), then the exact one when
// putting the approximation's refinement back on the input folds a quad.
Pass run_pass(const PassInput& in) {
  const bool approximate_first = in.options.sparsify_tolerance > 0;
  std::string refused;  // why the approximation was not used
  for (const bool approximate : {true, false}) {
    if (approximate && !approximate_first) continue;
    Pass p;
    try {
      if (run_steps(p, in, approximate, refused)) return p;
    } catch (const MeshingError& e) {
      p.failure = Failure::of(e);
      return p;
    }
    if (!approximate) throw std::logic_error("pipeline invariant 'the exact pass does not approximate' broken");
  }
  throw std::logic_error("pipeline invariant 'the exact pass ends the pass ladder' broken");
}

// A pass with other options, tried after the first.
struct Alternative {
  std::string key;  // the report entry ("remesh_alt_" gets its number when it runs)
  std::function<bool(const SurfaceReport& best, const SurfaceOptions& best_options)> when;
  std::function<SurfaceOptions(const SurfaceOptions& best_options)> options;
  AlternativeReport report;  // the options it changes
  std::string what;          // for the log
  double gain;               // used when its fit is below gain × the one it would replace
};

// Edges short after a sparsification: what the alternatives are for.
bool short_edges(const SurfaceReport& r) { return r.sparsify && r.sparsify->used && r.fit && r.fit->median < 0.8; }

// The passes tried after the first, in order; each runs when its `when` holds for the best pass
// so far.
std::vector<Alternative> alternative_ladder(const SurfaceMesh& input, const SurfaceOptions& o) {
  std::vector<Alternative> ladder;
  const double alt = o.sparsify_tolerance_alt;
  if (alt > 0 && alt != o.sparsify_tolerance) {
    // Curved regions were coarsened and the edges came out short: the other tolerance.
    AlternativeReport rep;
    rep.key = "tolerance_alt";
    rep.tolerance = alt;
    ladder.push_back({rep.key,
                      [](const SurfaceReport& r, const SurfaceOptions&) {
                        return short_edges(r) && r.sparsify->stats.approximated > 0 && r.sparsify->approximation_refused.empty();
                      },
                      [o, alt](const SurfaceOptions&) {
                        SurfaceOptions a = o;
                        a.sparsify_tolerance = alt;
                        return a;
                      },
                      rep, "tolerance " + std::to_string(alt).substr(0, 4), kClearGain});
  }
  const double angle_alt = o.sparsify_min_angle_alt;
  if (angle_alt > 0) {
    // The sparse triangles are bounded by the smallest angle they may have: smaller ones, so
    // fewer, larger triangles. Any gain in the fit is taken (the corner-sine guard still holds).
    AlternativeReport rep;
    rep.key = "min_angle_alt";
    rep.min_angle = angle_alt;
    ladder.push_back({rep.key,
                      [angle_alt](const SurfaceReport& r, const SurfaceOptions& best) {
                        return angle_alt < best.sparsify_min_angle && short_edges(r);
                      },
                      [angle_alt](const SurfaceOptions& best) {
                        SurfaceOptions a = best;
                        a.sparsify_min_angle = angle_alt;
                        return a;
                      },
                      rep, "smallest angle " + std::to_string(angle_alt).substr(0, 4) + " deg", 1.0});
  }
  if (o.remesh == 0 && o.sparsify_tolerance > 0) {
    // The sparse triangles are about as fine as the input (surface/remesh.h): remeshed at
    // lengths made for the size, with the job's sharp angle and with a larger one (the facets
    // of a coarsely drawn cylinder are then no feature lines). Any gain is taken, as above.
    // The second sharp angle only when it makes other input edges feature lines (else both
    // passes would be the same).
    std::vector<double> sharp{o.sharp_angle};
    if (surface::sharp_edges(input, o.remesh_sharp_angle) != surface::sharp_edges(input, o.sharp_angle)) {
      sharp.push_back(o.remesh_sharp_angle);
    }
    for (double length : o.remesh_alt) {
      for (double angle : sharp) {
        AlternativeReport rep;
        rep.key = "remesh_alt_";
        rep.length = length;
        rep.sharp_angle = angle;
        ladder.push_back({rep.key, [](const SurfaceReport& r, const SurfaceOptions&) { return short_edges(r); },
                          [length, angle](const SurfaceOptions& best) {
                            SurfaceOptions a = best;
                            a.remesh = length;
                            a.sharp_angle = angle;
                            return a;
                          },
                          rep, fmt::format("remeshing at {:g} x the size, sharp angle {:g} deg", length, angle), 1.0});
      }
    }
  }
  return ladder;
}

}  // namespace

SurfaceStageResult run_surface_stage(const SurfaceMesh& input, const surface::DensityField& field, const SurfaceOptions& options,
                                     const SchemeNeeds& needs, const std::string& name) {
  const bool quads = input.is_quad_mesh();
  Pass best = run_pass({input, quads, field, options, needs, name});
  std::vector<AlternativeReport> tried;
  if (!best.failure) {
    SurfaceOptions best_options = options;
    std::size_t remeshes = 0;
    for (Alternative& alt : alternative_ladder(input, options)) {
      if (!alt.when(best.report, best_options)) continue;
      AlternativeReport rep = alt.report;
      if (rep.key == "remesh_alt_") rep.key += std::to_string(remeshes++);
      const SurfaceOptions a = alt.options(best_options);
      const double first_fit = best.report.fit->mean_abs_log, first_sine = min_corner_sine(best.mesh);
      rep.first_fit = first_fit;
      rep.first_min_corner_sine = first_sine;
      progress::step(name + ": surface: pass " + rep.key);
      Pass p = run_pass({input, quads, field, a, needs, name});
      bool use = false;
      if (p.failure) {
        rep.unused = p.failure->what;
      } else {
        const double fit = p.report.fit->mean_abs_log, sine = min_corner_sine(p.mesh);
        rep.fit = fit;
        rep.min_corner_sine = sine;
        use = fit < alt.gain * first_fit && sine >= kSineKept * first_sine;
        if (!use) {
          rep.unused = fit < alt.gain * first_fit ? "its smallest corner sine is lower"
                       : alt.gain < 1             ? "its edges fit the density less than 5 % better"
                                                  : "its edges fit the density no better";
        }
      }
      if (use) {
        spdlog::info("{}: sparsified again with {}: mean |log(length / target)| {:.3f} against {:.3f}", name, alt.what, *rep.fit,
                     first_fit);
        rep.used = true;
        best_options = a;
        best = std::move(p);
      }
      tried.push_back(std::move(rep));
    }
  }
  if (!best.failure) lemma5_of_split(best, needs, name);
  SurfaceStageResult out;
  out.mesh = std::move(best.mesh);
  out.lemma5 = std::move(best.lemma5);
  out.report = std::move(best.report);
  out.report.alternatives = std::move(tried);
  out.failure = std::move(best.failure);
  return out;
}

}  // namespace hexcycle::pipeline
