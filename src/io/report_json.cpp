#include "io/report_json.h"

namespace hexcycle::io {

namespace {

using nlohmann::json;
using namespace pipeline;

json chords_json(const ChordCounts& c) {
  return {{"count", c.count},
          {"self_intersecting", c.self_intersecting},
          {"crossing_pairs", c.crossing_pairs},
          {"min_length", c.min_length},
          {"max_length", c.max_length}};
}

json fit_json(const LengthFit& f) {
  return {{"min", f.min},        {"p10", f.p10}, {"median", f.median},
          {"p90", f.p90},        {"max", f.max}, {"mean_abs_log", f.mean_abs_log},
          {"in_band", f.in_band}};
}

json coarse_scheme_json(const CoarseSchemeReport& r) {
  json j = {{"found", r.found}, {"states", r.states}};
  if (!r.found) j["reason"] = r.reason;
  return j;
}

// Whether the chord-uniform refinement was kept, both fits, and why not.
json uniform_json(const RefineReport& r) {
  if (!r.uniform_option) return {{"used", false}, {"unused", "off (stages.surface.uniform)"}};
  if (r.stats.fallback_used) return {{"used", false}, {"unused", "the general layout failed (fallback_used)"}};
  json j = {{"used", r.stats.uniform_used}};
  if (r.stats.general_fit > 0) j["general_fit"] = r.stats.general_fit;
  if (r.stats.uniform_fit > 0) j["uniform_fit"] = r.stats.uniform_fit;
  if (!r.stats.uniform_unused.empty()) j["unused"] = r.stats.uniform_unused;
  return j;
}

json refine_json(const RefineReport& r, bool timings) {
  const surface::RefineStats& s = r.stats;
  json j = {{"coarse_quads", s.coarse_quads},
            {"quads", s.quads},
            {"matching_cost", s.matching_cost},
            {"canonical_cycles", s.canonical_cycles},
            {"turning_cycles", s.turning_cycles},
            {"paths", s.paths},
            {"path_splits", s.path_splits},
            {"chords_frozen", s.chords_frozen},
            {"straight_retries", s.straight_retries},
            {"fallback_used", s.fallback_used},
            {"uniform", uniform_json(r)}};
  if (s.fallback_used) j["fallback_reason"] = s.fallback_reason;
  if (timings) {
    j["seconds"] = {{"model", s.seconds_model},
                    {"matching", s.seconds_matching},
                    {"decomposition", s.seconds_decomposition},
                    {"layout", s.seconds_layout},
                    {"checks", s.seconds_checks}};
  }
  return j;
}

json project_json(const surface::ProjectStats& p) {
  return {{"moved", p.moved},
          {"on_features", p.on_features},
          {"max_move", p.max_move},
          {"folded_before", p.folded_before},
          {"folded_quads", p.folded_quads},
          {"smoothing_moves", p.smoothing_moves},
          {"min_corner_sine_before", p.min_corner_before},
          {"min_corner_sine", p.min_corner_after}};
}

json coarsen_json(const surface::CoarsenStats& cs, bool timings) {
  json j = {{"collapses", cs.collapses},
            {"trials", cs.trials},
            {"quads_before", cs.quads_before},
            {"quads_after", cs.quads_after},
            {"chords_before", cs.chords_before},
            {"chords_after", cs.chords_after},
            {"predicted_fit_before", cs.fit_before},
            {"predicted_fit_after", cs.fit_after},
            {"min_corner_sine", cs.min_corner_sine},
            {"refused",
             {{"feature_line", cs.refused_feature},
              {"topology", cs.refused_topology},
              {"corner_sine", cs.refused_corner},
              {"predicted_fit", cs.refused_fit}}}};
  if (timings) j["seconds"] = cs.seconds;
  return j;
}

// A candidate's entries, added to its step's object `j`.
void add_candidate(json& j, const CandidateReport& c) {
  if (c.refine) {
    const surface::RefineStats& s = c.refine->stats;
    j["refine"] = {{"coarse_quads", s.coarse_quads},
                   {"quads", s.quads},
                   {"chords_frozen", s.chords_frozen},
                   {"fallback_used", s.fallback_used},
                   {"uniform", uniform_json(*c.refine)}};
  }
  if (c.project) {
    const surface::ProjectStats& p = *c.project;
    j["project"] = {{"moved", p.moved},
                    {"folded_before", p.folded_before},
                    {"folded_quads", p.folded_quads},
                    {"min_corner_sine", p.min_corner_after}};
  }
  if (c.fit) j["edge_length_over_target"] = fit_json(*c.fit);
  if (c.coarse_scheme) j["coarse_scheme"] = coarse_scheme_json(*c.coarse_scheme);
  if (!c.unused.empty()) j["unused"] = c.unused;
}

json sparsify_json(const SparsifyReport& r, bool timings) {
  const surface::SparsifyStats& s = r.stats;
  json j = {{"used", r.used},
            {"vertices_before", s.input_vertices},
            {"faces_before", s.input_faces},
            {"vertices", s.vertices},
            {"triangles", s.triangles},
            {"coarse_quads", r.coarse_quads},
            {"removed", s.removed},
            {"flips", s.flips},
            {"min_angle", s.min_angle_deg},
            {"area_change", s.area_change},
            {"volume_change", s.volume_change},
            {"approximated", s.approximated},
            {"max_deviation", s.max_deviation},
            {"detour", {{"removed", s.detour_removed}, {"put_back", s.put_back}}}};
  if (!r.approximation_refused.empty()) j["approximation_refused"] = r.approximation_refused;
  if (r.coarse_quads_without > 0) j["coarse_quads_without"] = r.coarse_quads_without;
  if (timings) j["seconds"] = s.seconds;
  return j;
}

json remesh_json(const RemeshReport& r, bool timings) {
  const surface::RemeshStats& rs = r.stats;
  json j = {{"length", r.length},
            {"vertices_before", rs.vertices_before},
            {"triangles_before", rs.triangles_before},
            {"vertices", rs.vertices},
            {"triangles", rs.triangles},
            {"corners", rs.corners},
            {"splits", rs.splits},
            {"collapses", rs.collapses},
            {"flips", rs.flips},
            {"moves", rs.moves},
            {"repairs", rs.repairs},
            {"min_angle", rs.min_angle_deg},
            {"max_off_input", rs.max_off_input}};
  if (timings) j["seconds"] = rs.seconds;
  return j;
}

json collapse_json(const surface::CollapseStats& cs, bool timings) {
  json j = {{"self_crossings_before", cs.self_crossings_before},
            {"self_crossings_after", cs.self_crossings_after},
            {"collapses", cs.collapses},
            {"splitting", cs.splitting},
            {"refused", cs.refused},
            {"quads_before", cs.quads_before},
            {"quads_after", cs.quads_after},
            {"moved", cs.moved},
            {"min_corner_sine", cs.min_corner_sine}};
  if (timings) j["seconds"] = cs.seconds;
  return j;
}

json merge_json(const MergeReport& r, bool timings) {
  const surface::MergeStats& s = r.stats;
  json j = {{"merges", s.merges},
            {"merges_before_split_back", s.merges_first},
            {"polygons", s.polygons},
            {"split_back", s.split_back},
            {"split_rounds", s.split_rounds},
            {"gave_up", s.gave_up},
            {"max_sides", s.max_sides},
            {"min_split_sine", s.min_split_sine},
            {"used", r.used}};
  if (timings) j["seconds"] = s.seconds;
  if (r.unmerged_fit) j["unmerged_mean_abs_log"] = *r.unmerged_fit;
  add_candidate(j, r.candidate);
  return j;
}

json pair_json(const PairReport& r, bool timings) {
  json j = json::object();
  if (r.stats) {
    const surface::PairStats& ps = *r.stats;
    j = {{"triangles", ps.triangles},
         {"regions", ps.regions},
         {"odd_regions", ps.odd_regions},
         {"midpoints", ps.midpoints},
         {"flips", ps.flips},
         {"flip_trials", ps.flip_trials},
         {"alone", ps.alone},
         {"lane_edges", ps.lane_edges},
         {"quads", ps.quads},
         {"min_corner_sine", ps.min_corner_sine}};
    if (timings) j["seconds"] = ps.seconds;
  }
  if (r.collapse) {
    const surface::CollapseStats& c = *r.collapse;
    j["collapse"] = {{"self_crossings_before", c.self_crossings_before},
                     {"self_crossings_after", c.self_crossings_after},
                     {"collapses", c.collapses},
                     {"quads_after", c.quads_after}};
  }
  if (r.cancel) j["cancel"] = {{"crossings_cancelled", r.cancel->crossings_cancelled}, {"quads_after", r.cancel->quads_after}};
  if (r.coarsen) j["coarsen"] = coarsen_json(*r.coarsen, timings);
  add_candidate(j, r.candidate);
  return j;
}

json coarse_choice_json(const CoarseChoiceReport& c) {
  json j = {{"split_mean_abs_log", c.split_fit}};
  if (c.merged_fit) j["merged_mean_abs_log"] = *c.merged_fit;
  if (c.pair_fit) j["pair_mean_abs_log"] = *c.pair_fit;
  j["used"] = to_string(c.used);
  return j;
}

json coarsened_json(const CoarsenReport& r, bool timings) {
  json j = r.stats ? coarsen_json(*r.stats, timings) : json::object();
  add_candidate(j, r.candidate);
  if (r.refined_min_corner_sine) j["refined_min_corner_sine"] = *r.refined_min_corner_sine;
  if (r.replaced_min_corner_sine) j["replaced_min_corner_sine"] = *r.replaced_min_corner_sine;
  j["used"] = r.used;
  if (r.replaced_fit) j["replaced_mean_abs_log"] = *r.replaced_fit;
  return j;
}

json alternative_json(const AlternativeReport& a) {
  json j = json::object();
  if (a.tolerance) j["tolerance"] = *a.tolerance;
  if (a.min_angle) j["min_angle"] = *a.min_angle;
  if (a.length) j["length"] = *a.length;
  if (a.sharp_angle) j["sharp_angle"] = *a.sharp_angle;
  j["used"] = a.used;
  j["first_mean_abs_log"] = a.first_fit;
  j["first_min_corner_sine"] = a.first_min_corner_sine;
  if (a.fit) j["mean_abs_log"] = *a.fit;
  if (a.min_corner_sine) j["min_corner_sine"] = *a.min_corner_sine;
  if (!a.unused.empty()) j["unused"] = a.unused;
  return j;
}

json failure_json(const Failure& f, const std::string& hint) {
  json j = {{"stage", to_string(f.stage)}, {"reason", f.what}};
  if (!hint.empty()) j["hint"] = hint;
  return j;
}

}  // namespace

json quality_json(const hex::QualitySummary& s) {
  auto histogram = [](const hex::Histogram& h) { return json{{"edges", h.edges}, {"counts", h.counts}}; };
  json j;
  j["hexes"] = s.hexes;
  j["inverted"] = s.inverted;
  j["degenerate"] = s.degenerate;
  j["min_scaled_jacobian"] = s.min_scaled_jacobian;
  j["avg_scaled_jacobian"] = s.mean_scaled_jacobian;
  j["avg_condition"] = s.mean_condition;
  j["max_condition"] = s.max_condition;
  j["infinite_condition"] = s.infinite_condition;
  j["histogram"] = {{"scaled_jacobian", histogram(s.scaled_jacobian_histogram)}, {"condition", histogram(s.condition_histogram)}};
  j["worst_hexes"] = s.worst_hexes;
  j["verdict"] = {{"min_scaled_jacobian", s.verdict_min_scaled_jacobian},
                  {"avg_scaled_jacobian", s.verdict_mean_scaled_jacobian},
                  {"avg_condition", s.verdict_mean_condition},
                  {"max_condition", s.verdict_max_condition},
                  {"inverted", s.verdict_inverted}};
  return j;
}

json surface_json(const SurfaceReport& r, bool timings) {
  json j = json::object();
  if (r.remesh) j["remesh"] = remesh_json(*r.remesh, timings);
  if (r.sparsify) j["sparsify"] = sparsify_json(*r.sparsify, timings);
  if (r.quadrangulate) {
    j["quadrangulate"] = {{"triangles", r.quadrangulate->input_triangles},
                          {"polygons", r.quadrangulate->input_polygons},
                          {"quads", r.quadrangulate->output_quads}};
  }
  if (r.collapse) j["collapse"] = collapse_json(*r.collapse, timings);
  if (r.cancel) {
    const surface::CancelStats& c = r.cancel->stats;
    j["cancel"] = {{"crossings_cancelled", c.crossings_cancelled},
                   {"self_intersecting_before", c.self_intersecting_before},
                   {"self_intersecting_after", c.self_intersecting_after},
                   {"split", c.split},
                   {"only_self_intersecting", r.cancel->only_self_intersecting}};
  }
  if (r.refine) j["refine"] = refine_json(*r.refine, timings);
  if (r.project) j["project"] = project_json(*r.project);
  if (r.coarse_scheme) j["coarse_scheme"] = coarse_scheme_json(*r.coarse_scheme);
  if (r.fit) j["edge_length_over_target"] = fit_json(*r.fit);
  if (r.merge) j["merge"] = merge_json(*r.merge, timings);
  if (r.coarse) j["coarse"] = coarse_choice_json(*r.coarse);
  if (r.pair) j["pair"] = pair_json(*r.pair, timings);
  if (r.coarsen) j["coarsen"] = coarsened_json(*r.coarsen, timings);
  for (const AlternativeReport& a : r.alternatives) j[a.key] = alternative_json(a);
  return j;
}

json hex_result_json(const HexStageResult& h, bool timings) {
  const hex::MeshComponentResult& r = *h.mesh;
  json j;
  j["status"] = "meshed";
  j["hexes"] = r.mesh.hexes.size();
  j["points"] = r.mesh.points.size();
  j["interior_points"] = r.stats.interior_points;
  j["scheme"] = {{"eliminations", r.stats.eliminations},
                 {"backtracks", r.stats.backtracks},
                 {"feasibility_checks", r.stats.feasibility_checks},
                 {"external_scheme_used", r.stats.external_scheme_used},
                 {"combinatorial_search_used", r.stats.combinatorial_search_used},
                 {"lemma5_coarse_complex", r.stats.lemma5_glued}};
  j["splits"] = r.stats.splits;
  j["splits_rejected"] = r.stats.splits_rejected;
  j["pillow"] = {{"used", r.stats.pillowed}};
  if (r.stats.pillowed) {
    j["pillow"]["reason"] = r.stats.pillow_reason;
    j["pillow"]["reused_split_complex"] = r.stats.pillow_reused_split;
  }
  if (!r.stats.pillow_tried.empty()) j["pillow"]["tried"] = r.stats.pillow_tried;
  if (r.stats.pillow_retry_min_sj > 0) j["pillow"]["without_min_scaled_jacobian"] = r.stats.pillow_retry_min_sj;
  if (!h.split_failure.empty()) j["split_failure"] = h.split_failure;
  if (!h.lemma5_retry.empty()) j["lemma5_retry"] = h.lemma5_retry;
  if (!h.valence_retry.empty()) j["valence_retry"] = h.valence_retry;
  if (!h.valence_quality.empty()) {
    j["valence_quality_retry"] = {
        {"result", h.valence_quality}, {"kept", h.valence_quality_kept}, {"first_min_scaled_jacobian", h.valence_quality_min_sj}};
  }
  j["quality"] = quality_json(r.quality);
  j["smoothing"] = {{"untangled", r.stats.smoothing.untangled},
                    {"inverted_before", r.stats.smoothing.inverted_before},
                    {"min_scaled_jacobian_before", r.stats.smoothing.min_sj_before}};
  if (r.stats.floor.floor_iterations > 0) {
    j["smoothing"]["floor"] = {{"iterations", r.stats.floor.floor_iterations},
                               {"min_scaled_jacobian_before", r.stats.floor.min_sj_before},
                               {"mean_scaled_jacobian_before", r.stats.floor.mean_sj_before}};
  }
  if (timings) {
    j["seconds"] = {{"search", r.stats.search_seconds},
                    {"build", r.stats.build_seconds},
                    {"check", r.stats.check_seconds},
                    {"split", r.stats.split_seconds},
                    {"smooth", r.stats.smooth_seconds}};
  }
  return j;
}

json component_json(const ComponentResult& r, const std::string& name, const std::string& source, bool timings) {
  json j;
  j["name"] = name;
  j["source"] = source;
  j["input"] = {{"vertices", r.input.vertices},
                {"edges", r.input.edges},
                {"faces", r.input.faces},
                {"euler_characteristic", r.input.euler_characteristic},
                {"genus", r.input.genus}};
  if (r.chords_before) j["chords_before"] = chords_json(*r.chords_before);
  j["surface"] = surface_json(r.surface.report, timings);
  if (r.surface.failure) {
    j["status"] = to_string(r.status);
    j["failure"] = failure_json(*r.surface.failure, "");
  } else {
    j["quads"] = r.surface.mesh.num_faces();
    j["vertices"] = r.surface.mesh.num_vertices();
    j["chords"] = chords_json(*r.chords);
    j["status"] = to_string(r.status);
    if (r.hex && r.hex->mesh) {
      j["hex"] = hex_result_json(*r.hex, timings);
    } else if (r.hex) {
      j["hex"] = {{"status", "failed"}, {"stage", to_string(r.hex->failure->stage)}, {"reason", r.hex->failure->what}};
      j["failure"] = failure_json(*r.hex->failure, r.hint);
    } else if (r.failure) {
      j["failure"] = failure_json(*r.failure, r.hint);
    }
  }
  if (r.handles) {
    json cycles = json::array();
    for (const HandleReport::Cycle& c : r.handles->cycles) {
      json disc = {{"quads", c.disc.quads}, {"interior_points", c.disc.interior}};
      if (c.disc.grid_a > 0) {
        disc["grid"] = {c.disc.grid_a, c.disc.grid_b};
      } else {
        disc["algorithm1"] = {{"corner_quads", c.disc.corner_quads}, {"labels", c.disc.groups}, {"paired_chords", c.disc.paired}};
      }
      cycles.push_back({{"length", c.disc.boundary}, {"cost", c.cost}, {"disc", std::move(disc)}});
    }
    j["handles"] = {{"genus", r.handles->genus}, {"cutting_cycles", std::move(cycles)}, {"ball_quads", r.handles->ball_quads}};
    if (r.handles->parity_doubled_chords > 0) {
      j["handles"]["parity"] = {{"doubled_chords", r.handles->parity_doubled_chords},
                                {"quads_before", r.handles->parity_quads_before}};
    }
    if (timings) j["handles"]["seconds"] = r.handles->seconds;
  }
  if (!r.cancel_attempts.empty()) {
    json attempts = json::array();
    for (const CancelAttempt& a : r.cancel_attempts) {
      attempts.push_back({{"cancel", to_string(a.mode)},
                          {"surface", collapse_json(a.collapse, timings)},
                          {"failure", failure_json(a.failure, a.hint)}});
    }
    j["cancel_attempts"] = std::move(attempts);
  }
  return j;
}

}  // namespace hexcycle::io
