#include "pipeline/coarse_candidates.h"

#include <algorithm>
#include <array>
#include <limits>
#include <map>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "hex/scheme_search.h"
#include "surface/cancel.h"
#include "surface/coarsen.h"
#include "surface/collapse.h"
#include "surface/pair.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"

namespace hexcycle::pipeline {

namespace {

constexpr std::size_t kCandidateSearchChecks = 100000;  // feasibility checks for a candidate's coarse scheme

// A candidate's coarse mesh refined, with the report.
surface::RefineResult refine_candidate(const SurfaceMesh& coarse, const surface::DensityField& field, const CandidateContext& ctx,
                                       CandidateReport& report) {
  surface::RefineResult rr = surface::refine(coarse, field, refine_options(ctx.options, ctx.name));
  report.refine = RefineReport{rr.stats, ctx.options.uniform};
  return rr;
}

// A candidate's refinement put back on the input (surface/project.h); false, with the reason in
// the report, when that folds a quad.
bool project_candidate(surface::RefineResult& rr, const SurfaceMesh& coarse, const surface::CoarseOnInput& where,
                       const surface::SparsifyResult& sparse, const CandidateContext& ctx, CandidateReport& report) {
  const surface::ProjectStats pj =
      surface::project_refinement(rr.mesh, rr.coarse_face, coarse, rr.subdivisions, where, sparse, ctx.options.smooth_sweeps);
  report.project = pj;
  if (pj.folded_quads > pj.folded_before) {
    report.unused = "refined quads folded when put back on the input: " + std::to_string(pj.folded_quads);
    return false;
  }
  return true;
}

// The end of a candidate's trial (out.rr is its refinement of `coarse`): it is used when its
// edges fit the density better than fit_to_beat (mean |log(length / target)|; `worse` says why
// not) and the coarse scheme search, capped because the split is there to fall back on, finds a
// scheme. Fills out.fit, out.lemma5 and out.coarse, and the report.
bool accept_candidate(CoarseCandidate& out, SurfaceMesh coarse, const surface::DensityField& field, double fit_to_beat,
                      const char* worse, const CandidateContext& ctx, CandidateReport& report) {
  out.fit = length_fit(out.rr.mesh, field);
  report.fit = out.fit;
  if (out.fit.mean_abs_log >= fit_to_beat) {
    report.unused = worse;  // the scheme search is not needed then
    return false;
  }
  hex::SearchOptions search = ctx.search;
  search.max_checks = std::min<decltype(search.max_checks)>(search.max_checks, kCandidateSearchChecks);
  CoarseSchemeReport scheme;
  out.lemma5 = lemma5_scheme(coarse, out.rr, search, ctx.name, &scheme, false);
  report.coarse_scheme = scheme;
  if (!scheme.found) {
    report.unused = "the coarse mesh has no elimination scheme";
    return false;
  }
  out.coarse = std::move(coarse);
  return true;
}

// The chord collapses of surface/coarsen.h on a candidate's coarse mesh; their stats in *stats.
surface::CoarsenResult coarsen(const SurfaceMesh& coarse, const surface::CoarseOnInput& where,
                               const surface::SparsifyResult& sparse, const surface::DensityField& field,
                               const CandidateContext& ctx, std::optional<surface::CoarsenStats>& stats) {
  surface::CoarsenOptions o;
  o.name = ctx.name;
  o.smooth_sweeps = ctx.options.smooth_sweeps;
  surface::CoarsenResult cr = surface::coarsen_chords(coarse, where, sparse, field, o);
  stats = cr.stats;
  return cr;
}

}  // namespace

surface::RefineOptions refine_options(const SurfaceOptions& options, const std::string& name) {
  surface::RefineOptions ro;
  ro.name = name;
  ro.uniform_candidate = options.uniform;
  return ro;
}

hex::Scheme lemma5_scheme(const SurfaceMesh& coarse, const surface::RefineResult& rr, const hex::SearchOptions& search,
                          const std::string& name, CoarseSchemeReport* report, bool warn) {
  hex::Scheme s;
  s.inserted = rr.order.inserted;
  s.coarse = coarse;
  for (FaceId f : rr.coarse_face) s.coarse_face.push_back(f.idx());
  for (std::size_t k = 0; k < rr.order.inserted; ++k) s.order.push_back({rr.order.chords[k].first, rr.order.chords[k].second});
  const ChordSet chords = compute_chords(coarse);
  std::vector<std::uint32_t> coarse_order;
  hex::SearchResult sr;
  if (search.max_checks > 0) {
    sr = hex::search_scheme(coarse, search, std::nullopt);
  } else {
    sr.failure = "the combinatorial search is off (stages.hex.search_checks = 0)";
  }
  spdlog::debug("{}: coarse scheme search on {} quads ({} chords): {}, {} states, {} checks, {} descents, {:.3f} s", name,
                coarse.num_faces(), chords.chords.size(), sr.scheme ? "found" : "not found", sr.stats.states,
                sr.stats.feasibility_checks, sr.stats.restarts, sr.stats.seconds);
  CoarseSchemeReport r{sr.scheme.has_value(), sr.stats.states, ""};
  if (sr.scheme) {
    std::vector<char> seen(chords.chords.size(), 0);
    for (const hex::ChordRef& ref : sr.scheme->order) {
      const std::uint32_t c = *hex::chord_of_edge(coarse, chords, ref);
      seen[c] = 1;
      coarse_order.push_back(c);
    }
    for (std::uint32_t c = 0; c < chords.chords.size(); ++c) {
      if (!seen[c]) coarse_order.push_back(c);  // the final three
    }
  } else {
    spdlog::log(warn ? spdlog::level::warn : spdlog::level::debug,
                "{}: no elimination scheme of the coarse mesh found ({}); the Lemma 5 order is incomplete", name, sr.failure);
    r.reason = sr.failure;
    for (std::uint32_t c = 0; c < chords.chords.size(); ++c) coarse_order.push_back(c);
  }
  if (report) *report = r;
  for (std::uint32_t c : coarse_order) {
    const auto& [u, v] = rr.order.chords[rr.order.inserted + c];
    s.order.push_back({u, v});
  }
  return s;
}

std::optional<CoarseCandidate> refine_merged(const surface::MergeResult& merged, const SurfaceMesh& triangles,
                                             const surface::SparsifyResult* sparse, const CandidateContext& ctx,
                                             double fit_to_beat, CandidateReport& report) {
  surface::QuadrangulateOptions qo;
  qo.name = ctx.name;
  qo.shaped_triangles = true;
  qo.split_quads = true;
  // Its chords are simple: merge_coplanar checks its output (split_self_crossings), refine its input.
  SurfaceMesh coarse = surface::quadrangulate(merged.mesh, qo).mesh;
  CoarseCandidate out;
  out.rr = refine_candidate(coarse, ctx.field, ctx, report);
  if (sparse) {
    std::vector<std::uint32_t> patch(merged.mesh.num_faces());
    for (FaceId f : triangles.faces()) patch[merged.polygon[f.idx()]] = sparse->face_patch[f.idx()];
    const surface::CoarseOnInput where = surface::quadrangulation_on_input(coarse, merged.mesh, patch, merged.feature_edge);
    if (!project_candidate(out.rr, coarse, where, *sparse, ctx, report)) return std::nullopt;
  }
  if (!accept_candidate(out, std::move(coarse), ctx.field, fit_to_beat, "its edges fit the density less than 5 % better", ctx,
                        report)) {
    return std::nullopt;
  }
  return out;
}

std::optional<CoarseCandidate> refine_paired(const SurfaceMesh& triangles, const surface::SparsifyResult* sparse,
                                             const CandidateContext& ctx, double sharp_angle, double fit_to_beat,
                                             PairReport& report) {
  surface::PairOptions po;
  po.sharp_angle_deg = sharp_angle;
  // With putting back, the regions are the sparsification's patches: its feature edges (fixed on
  // the input) bound them, not the bends of the approximate surface. Without (an exact
  // sparsification), only coplanar triangles pair: the refinement's points then lie in the
  // input's planes.
  if (sparse) {
    po.sharp_angle_deg = 180;
  } else {
    po.max_bend_deg = ctx.options.plane_angle;
  }
  const std::vector<char> no_features;
  surface::PairOutcome pair = surface::pair_triangles(triangles, sparse ? sparse->feature_edge : no_features, po);
  const surface::PairStats& ps = pair.stats;
  report.stats = ps;
  if (!pair.result) {
    report.candidate.unused = pair.failure;
    return std::nullopt;
  }
  // Collapses and §3.1 keep face groups: while they run, a quad's group is its region.
  SurfaceMesh coarse = pair.result->mesh;
  std::vector<int> group_of_region(ps.regions, 0);
  std::vector<std::uint32_t> patch_of_region(ps.regions, 0);
  for (FaceId f : coarse.faces()) {
    const std::uint32_t r = pair.result->face_region[f.idx()];
    group_of_region[r] = coarse.group(f);
    coarse.set_group(f, static_cast<int>(r));
  }
  if (sparse) {
    // A region lies in one patch of the sparse mesh: its faces are joined across no feature edge.
    const std::vector<std::uint32_t>& tri_region = pair.result->triangle_region;
    for (FaceId f : triangles.faces()) patch_of_region[tri_region[f.idx()]] = sparse->face_patch[f.idx()];
  }
  if (compute_chords(coarse).self_intersecting() > 0) {
    surface::CollapseOptions lo;
    lo.name = ctx.name;
    lo.sharp_angle_deg = sharp_angle;
    surface::CollapseResult col = surface::collapse_self_crossings(coarse, lo);
    report.collapse = col.stats;
    coarse = std::move(col.mesh);
  }
  surface::CancelOptions co;
  co.name = ctx.name;
  co.only_self_intersecting = true;
  surface::CancelResult cr = surface::cancel_self_intersections(coarse, co);
  report.cancel = cr.stats;
  coarse = std::move(cr.mesh);
  // The density field by region instead of by group.
  surface::DensityField by_region = ctx.field;
  by_region.group_size.clear();
  for (std::uint32_t r = 0; r < ps.regions; ++r) {
    const auto it = ctx.field.group_size.find(group_of_region[r]);
    if (it != ctx.field.group_size.end()) by_region.group_size[static_cast<int>(r)] = it->second;
  }
  surface::CoarseOnInput where;
  if (sparse) {
    const auto patch = [&](FaceId f) { return patch_of_region[static_cast<std::uint32_t>(coarse.group(f))]; };
    for (FaceId f : coarse.faces()) where.face_region.push_back(patch(f));
    for (EdgeId e : coarse.edges()) {
      const HalfedgeId h = SurfaceMesh::halfedge(e);
      where.feature_edge.push_back(patch(coarse.face(h)) != patch(coarse.face(SurfaceMesh::twin(h))) ? 1 : 0);
    }
    // The sparse vertices that the collapses did not move are on the input already.
    std::map<std::array<double, 3>, char> on_input;
    for (VertexId v : triangles.vertices())
      on_input[{triangles.position(v).x, triangles.position(v).y, triangles.position(v).z}] = 1;
    for (VertexId v : coarse.vertices()) {
      const Vec3& p = coarse.position(v);
      where.fixed.push_back(on_input.count({p.x, p.y, p.z}) ? 1 : 0);
    }
    if (ctx.options.coarsen) {
      // §3.1's split halves the pairs' quads along the chords it doubles: chord collapses
      // (surface/coarsen.h) take back those the density does not need.
      surface::CoarsenResult cn = coarsen(coarse, where, *sparse, by_region, ctx, report.coarsen);
      coarse = std::move(cn.mesh);
      where = std::move(cn.where);
    }
  }
  CoarseCandidate out;
  out.rr = refine_candidate(coarse, by_region, ctx, report.candidate);
  if (sparse && !project_candidate(out.rr, coarse, where, *sparse, ctx, report.candidate)) return std::nullopt;
  for (FaceId f : out.rr.mesh.faces()) {
    out.rr.mesh.set_group(f, group_of_region[static_cast<std::uint32_t>(coarse.group(out.rr.coarse_face[f.idx()]))]);
  }
  for (FaceId f : coarse.faces()) coarse.set_group(f, group_of_region[static_cast<std::uint32_t>(coarse.group(f))]);
  if (!accept_candidate(out, std::move(coarse), ctx.field, fit_to_beat, "its edges fit the density no better", ctx,
                        report.candidate)) {
    return std::nullopt;
  }
  return out;
}

std::optional<CoarseCandidate> refine_coarsened(const SurfaceMesh& split, const surface::SparsifyResult& sparse,
                                                const CandidateContext& ctx, double fit_to_beat, CoarsenReport& report) {
  surface::CoarsenResult cr = coarsen(split, surface::split_on_input(split, sparse), sparse, ctx.field, ctx, report.stats);
  if (cr.stats.collapses == 0) {
    report.candidate.unused = "no chord collapse is valid and predicted to fit the density better";
    return std::nullopt;
  }
  CoarseCandidate out;
  out.rr = refine_candidate(cr.mesh, ctx.field, ctx, report.candidate);
  if (!project_candidate(out.rr, cr.mesh, cr.where, sparse, ctx, report.candidate)) return std::nullopt;
  if (!accept_candidate(out, std::move(cr.mesh), ctx.field, fit_to_beat, "its edges fit the density less than 5 % better", ctx,
                        report.candidate)) {
    return std::nullopt;
  }
  return out;
}

}  // namespace hexcycle::pipeline
