#include "io/coarse_candidates.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/chords.h"
#include "core/errors.h"
#include "io/pipeline.h"
#include "surface/cancel.h"
#include "surface/collapse.h"
#include "surface/pair.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"

namespace hexcycle::io {

namespace {


constexpr std::size_t kPairedSearchChecks = 100000;  // feasibility checks for the paired coarse mesh's scheme


// A candidate's coarse mesh refined, with the report.
surface::RefineResult refine_candidate(const SurfaceMesh& coarse, const surface::DensityField& field, const Job& job,
                                       const std::string& name, nlohmann::json& report) {
  surface::RefineResult rr = surface::refine(coarse, field, refine_options(job, name));
  report["refine"] = {{"coarse_quads", rr.stats.coarse_quads}, {"quads", rr.stats.quads},
                      {"chords_frozen", rr.stats.chords_frozen}, {"fallback_used", rr.stats.fallback_used},
                      {"uniform", uniform_summary(rr.stats, job)}};
  return rr;
}

// A candidate's refinement put back on the input (surface/project.h); false, with the reason in
// the report, when that folds a quad.
bool project_candidate(surface::RefineResult& rr, const SurfaceMesh& coarse, const surface::CoarseOnInput& where,
                       const surface::SparsifyResult& sparse, const Job& job, nlohmann::json& report) {
  const surface::ProjectStats pj =
      surface::project_refinement(rr.mesh, rr.coarse_face, coarse, rr.subdivisions, where, sparse, job.surface.smooth_sweeps);
  report["project"] = {{"moved", pj.moved}, {"folded_before", pj.folded_before}, {"folded_quads", pj.folded_quads},
                       {"min_corner_sine", pj.min_corner_after}};
  if (pj.folded_quads > pj.folded_before) {
    report["unused"] = "refined quads folded when put back on the input: " + std::to_string(pj.folded_quads);
    return false;
  }
  return true;
}

// The end of a candidate's trial (out.rr is its refinement of `coarse`): it is used when its
// edges fit the density better than fit_to_beat (mean |log(length / target)|; `worse` says why
// not) and the coarse scheme search, capped because the split is there to fall back on, finds a
// scheme. Fills out.length, out.lemma5 and out.coarse, and the report.
bool accept_candidate(CoarseCandidate& out, SurfaceMesh coarse, const surface::DensityField& field, double fit_to_beat,
                      const char* worse, const Job& job, const std::string& name, int group, nlohmann::json& report) {
  out.length = length_ratio_summary(out.rr.mesh, field);
  report["edge_length_over_target"] = out.length;
  if (out.length["mean_abs_log"].get<double>() >= fit_to_beat) {
    report["unused"] = worse;  // the scheme search is not needed then
    return false;
  }
  nlohmann::json scheme;
  hex::SearchOptions search = hex_options(job.hex, name, group).scheme.search;
  search.max_checks = std::min<decltype(search.max_checks)>(search.max_checks, kPairedSearchChecks);
  out.lemma5 = lemma5_scheme(coarse, out.rr, search, name, &scheme, false);
  report["coarse_scheme"] = scheme;
  if (!scheme["found"].get<bool>()) {
    report["unused"] = "the coarse mesh has no elimination scheme";
    return false;
  }
  out.coarse = std::move(coarse);
  return true;
}

// The chord collapses of surface/coarsen.h on a candidate's coarse mesh, with the report.
surface::CoarsenResult coarsen(const SurfaceMesh& coarse, const surface::CoarseOnInput& where, const surface::SparsifyResult& sparse,
                               const surface::DensityField& field, const Job& job, const std::string& name, nlohmann::json& report) {
  surface::CoarsenOptions o;
  o.name = name;
  o.smooth_sweeps = job.surface.smooth_sweeps;
  surface::CoarsenResult cr = surface::coarsen_chords(coarse, where, sparse, field, o);
  const surface::CoarsenStats& cs = cr.stats;
  report = {{"collapses", cs.collapses},         {"trials", cs.trials},
            {"quads_before", cs.quads_before},   {"quads_after", cs.quads_after},
            {"chords_before", cs.chords_before}, {"chords_after", cs.chords_after},
            {"predicted_fit_before", cs.fit_before}, {"predicted_fit_after", cs.fit_after},
            {"min_corner_sine", cs.min_corner_sine},
            {"refused", {{"feature_line", cs.refused_feature}, {"topology", cs.refused_topology},
                         {"corner_sine", cs.refused_corner}, {"predicted_fit", cs.refused_fit}}}};
  if (job.output.timings) report["seconds"] = cs.seconds;
  return cr;
}

}  // namespace

surface::RefineOptions refine_options(const Job& job, const std::string& name) {
  surface::RefineOptions ro;
  ro.name = name;
  ro.uniform_candidate = job.surface.uniform;
  return ro;
}

nlohmann::json uniform_summary(const surface::RefineStats& stats, const Job& job) {
  if (!job.surface.uniform) return {{"used", false}, {"unused", "off (stages.surface.uniform)"}};
  if (stats.fallback_used) return {{"used", false}, {"unused", "the general layout failed (fallback_used)"}};
  nlohmann::json j = {{"used", stats.uniform_used}};
  if (stats.general_fit > 0) j["general_fit"] = stats.general_fit;
  if (stats.uniform_fit > 0) j["uniform_fit"] = stats.uniform_fit;
  if (!stats.uniform_unused.empty()) j["unused"] = stats.uniform_unused;
  return j;
}

// Edge length divided by the local target size: quantiles for the report.
nlohmann::json length_ratio_summary(const SurfaceMesh& m, const surface::DensityField& field) {
  std::vector<double> r = surface::length_ratios(m, field);
  std::sort(r.begin(), r.end());
  auto q = [&](double t) { return r.empty() ? 0.0 : r[static_cast<std::size_t>(std::floor(t * static_cast<double>(r.size() - 1)))]; };
  double log_sum = 0;
  std::size_t in_band = 0;
  for (double x : r) {
    log_sum += std::abs(std::log(x));
    in_band += x >= 0.8 && x <= 1.25 ? 1 : 0;
  }
  const double n = r.empty() ? 1.0 : static_cast<double>(r.size());
  return {{"min", q(0)},           {"p10", q(0.1)},          {"median", q(0.5)}, {"p90", q(0.9)}, {"max", q(1)},
          {"mean_abs_log", log_sum / n}, {"in_band", static_cast<double>(in_band) / n}};
}

std::optional<CoarseCandidate> refine_merged(const surface::MergeResult& merged, const SurfaceMesh& triangles,
                                             const surface::SparsifyResult* sparse, const surface::DensityField& field,
                                             const Job& job, const std::string& name, int group, double fit_to_beat,
                                             nlohmann::json& report) {
  surface::QuadrangulateOptions qo;
  qo.name = name;
  qo.shaped_triangles = true;
  qo.split_quads = true;
  // Its chords are simple: merge_coplanar checks its output (split_self_crossings), refine its input.
  SurfaceMesh coarse = surface::quadrangulate(merged.mesh, qo).mesh;
  CoarseCandidate out;
  out.rr = refine_candidate(coarse, field, job, name, report);
  if (sparse) {
    std::vector<std::uint32_t> patch(merged.mesh.num_faces());
    for (FaceId f : triangles.faces()) patch[merged.polygon[f.idx()]] = sparse->face_patch[f.idx()];
    const surface::CoarseOnInput where = surface::quadrangulation_on_input(coarse, merged.mesh, patch, merged.feature_edge);
    if (!project_candidate(out.rr, coarse, where, *sparse, job, report)) return std::nullopt;
  }
  if (!accept_candidate(out, std::move(coarse), field, fit_to_beat, "its edges fit the density less than 5 % better", job, name,
                        group, report)) {
    return std::nullopt;
  }
  return out;
}

std::optional<CoarseCandidate> refine_paired(const SurfaceMesh& triangles, const surface::SparsifyResult* sparse,
                                              const surface::DensityField& field, const Job& job, const std::string& name,
                                              int group, double fit_to_beat, nlohmann::json& report) {
  surface::PairOptions po;
  po.sharp_angle_deg = job.surface.sharp_angle;
  // With putting back, the regions are the sparsification's patches: its feature edges (fixed on
  // the input) bound them, not the bends of the approximate surface. Without (an exact
  // sparsification), only coplanar triangles pair: the refinement's points then lie in the
  // input's planes.
  if (sparse) {
    po.sharp_angle_deg = 180;
  } else {
    po.max_bend_deg = job.surface.plane_angle;
  }
  const std::vector<char> no_features;
  surface::PairOutcome pair = surface::pair_triangles(triangles, sparse ? sparse->feature_edge : no_features, po);
  const surface::PairStats& ps = pair.stats;
  report = {{"triangles", ps.triangles},   {"regions", ps.regions},         {"odd_regions", ps.odd_regions},
            {"midpoints", ps.midpoints},   {"flips", ps.flips},             {"flip_trials", ps.flip_trials},
            {"alone", ps.alone},           {"lane_edges", ps.lane_edges},   {"quads", ps.quads},
            {"min_corner_sine", ps.min_corner_sine}};
  if (job.output.timings) report["seconds"] = ps.seconds;
  if (!pair.result) {
    report["unused"] = pair.failure;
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
    lo.name = name;
    lo.sharp_angle_deg = job.surface.sharp_angle;
    surface::CollapseResult col = surface::collapse_self_crossings(coarse, lo);
    report["collapse"] = {{"self_crossings_before", col.stats.self_crossings_before},
                          {"self_crossings_after", col.stats.self_crossings_after}, {"collapses", col.stats.collapses},
                          {"quads_after", col.stats.quads_after}};
    coarse = std::move(col.mesh);
  }
  surface::CancelOptions co;
  co.name = name;
  co.only_self_intersecting = true;
  surface::CancelResult cr = surface::cancel_self_intersections(coarse, co);
  report["cancel"] = {{"crossings_cancelled", cr.stats.crossings_cancelled}, {"quads_after", cr.stats.quads_after}};
  coarse = std::move(cr.mesh);
  // The density field by region instead of by group.
  surface::DensityField by_region = field;
  by_region.group_size.clear();
  for (std::uint32_t r = 0; r < ps.regions; ++r) {
    const auto it = field.group_size.find(group_of_region[r]);
    if (it != field.group_size.end()) by_region.group_size[static_cast<int>(r)] = it->second;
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
    for (VertexId v : triangles.vertices()) on_input[{triangles.position(v).x, triangles.position(v).y, triangles.position(v).z}] = 1;
    for (VertexId v : coarse.vertices()) {
      const Vec3& p = coarse.position(v);
      where.fixed.push_back(on_input.count({p.x, p.y, p.z}) ? 1 : 0);
    }
    if (job.surface.coarsen) {
      // §3.1's split halves the pairs' quads along the chords it doubles: chord collapses
      // (surface/coarsen.h) take back those the density does not need.
      nlohmann::json cj;
      surface::CoarsenResult cn = coarsen(coarse, where, *sparse, by_region, job, name, cj);
      report["coarsen"] = cj;
      coarse = std::move(cn.mesh);
      where = std::move(cn.where);
    }
  }
  CoarseCandidate out;
  out.rr = refine_candidate(coarse, by_region, job, name, report);
  if (sparse && !project_candidate(out.rr, coarse, where, *sparse, job, report)) return std::nullopt;
  for (FaceId f : out.rr.mesh.faces()) {
    out.rr.mesh.set_group(f, group_of_region[static_cast<std::uint32_t>(coarse.group(out.rr.coarse_face[f.idx()]))]);
  }
  for (FaceId f : coarse.faces()) coarse.set_group(f, group_of_region[static_cast<std::uint32_t>(coarse.group(f))]);
  if (!accept_candidate(out, std::move(coarse), field, fit_to_beat, "its edges fit the density no better", job, name, group,
                        report)) {
    return std::nullopt;
  }
  return out;
}

std::optional<CoarseCandidate> refine_coarsened(const SurfaceMesh& split, const surface::SparsifyResult& sparse,
                                                const surface::DensityField& field, const Job& job, const std::string& name,
                                                int group, double fit_to_beat, nlohmann::json& report) {
  surface::CoarsenResult cr = coarsen(split, surface::split_on_input(split, sparse), sparse, field, job, name, report);
  const surface::CoarsenStats& cs = cr.stats;
  if (cs.collapses == 0) {
    report["unused"] = "no chord collapse is valid and predicted to fit the density better";
    return std::nullopt;
  }
  CoarseCandidate out;
  out.rr = refine_candidate(cr.mesh, field, job, name, report);
  if (!project_candidate(out.rr, cr.mesh, cr.where, sparse, job, report)) return std::nullopt;
  if (!accept_candidate(out, std::move(cr.mesh), field, fit_to_beat, "its edges fit the density less than 5 % better", job, name,
                        group, report)) {
    return std::nullopt;
  }
  return out;
}

}  // namespace hexcycle::io
