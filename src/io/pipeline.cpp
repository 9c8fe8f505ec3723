#include "io/pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "core/topology.h"
#include "hex/scheme_search.h"
#include "io/coarse_candidates.h"
#include "surface/cancel.h"
#include "surface/collapse.h"
#include "surface/merge.h"
#include "surface/project.h"
#include "surface/quadrangulate.h"
#include "surface/refine.h"
#include "surface/regions.h"
#include "surface/remesh.h"
#include "surface/sparsify.h"

namespace hexcycle::io {

namespace {

nlohmann::json chord_summary(const SurfaceMesh& mesh) {
  const ChordSet chords = compute_chords(mesh);
  std::size_t min_len = chords.chords.empty() ? 0 : SIZE_MAX, max_len = 0;
  for (const Chord& ch : chords.chords) {
    min_len = std::min(min_len, ch.length());
    max_len = std::max(max_len, ch.length());
  }
  return {{"count", chords.chords.size()},
          {"self_intersecting", chords.self_intersecting()},
          {"crossing_pairs", chords.crossings.size()},
          {"min_length", min_len},
          {"max_length", max_len}};
}

bool all_quads(const SurfaceMesh& m) { return m.is_quad_mesh(); }

// The smallest sine of a quad corner angle, negative where a corner turns against its quad's
// (Newell) normal. O(n).
double min_corner_sine(const SurfaceMesh& m) {
  double worst = 1;
  for (FaceId f : m.faces()) {
    const std::vector<VertexId> v = m.face_vertices(f);
    const Vec3 n = face_normal(m, f);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec3 a = m.position(v[(i + 1) % v.size()]) - m.position(v[i]), b = m.position(v[(i + v.size() - 1) % v.size()]) - m.position(v[i]);
      const double len = norm(a) * norm(b);
      worst = std::min(worst, len > 0 ? dot(cross(a, b), n) / len : -1.0);
    }
  }
  return worst;
}

}  // namespace

surface::DensityField density_field(const DensitySpec& spec, const SurfaceMesh& input) {
  surface::DensityField f;
  f.keep = spec.type == "keep";
  f.size = spec.size;
  if (spec.type == "input") f.samples = std::make_shared<const surface::SizeSamples>(input, spec.scale);
  f.group_size = spec.group_size;
  for (const AttractorSpec& a : spec.attractors) {
    surface::Attractor t;
    t.kind = a.type == "box" ? surface::Attractor::Kind::box : surface::Attractor::Kind::point;
    t.a = a.a;
    t.b = a.b;
    t.radius = a.radius;
    t.size = a.size;
    t.growth = a.growth;
    f.attractors.push_back(t);
  }
  return f;
}

hex::HexOptions hex_options(const HexStageOptions& stage, const std::string& component, int group) {
  hex::HexOptions o;
  o.component = component;
  o.group = group;
  o.scheme.sharp_angle_deg = stage.sharp_angle;
  o.scheme.max_backtracks = stage.max_backtracks;
  o.scheme.max_depth = stage.max_depth;
  o.scheme.sweeps = stage.sweeps;
  o.scheme.combinatorial = stage.search_checks > 0;
  o.scheme.search.max_checks = static_cast<std::size_t>(stage.search_checks);
  if (stage.lookahead_checks == 0) o.scheme.lookahead_max_faces = 0;
  o.scheme.lookahead_max_checks = static_cast<std::size_t>(stage.lookahead_checks);
  o.embed.smooth = stage.smooth;
  o.embed.smoothing.max_untangle_rounds = stage.untangle_rounds;
  o.scheme.valence_weight = stage.valence_weight;
  o.valence_retry = stage.valence_retry;
  o.valence_retry_sj = stage.valence_retry_sj;
  o.split = stage.split == "never" ? hex::SplitMode::never : hex::SplitMode::automatic;
  o.pillow = stage.pillow == "always" ? hex::PillowMode::always
             : stage.pillow == "never" ? hex::PillowMode::never
                                       : hex::PillowMode::automatic;
  o.pillow_retry_sj = stage.pillow_retry_sj;
  return o;
}

nlohmann::json quality_json(const hex::QualitySummary& s) {
  auto histogram = [](const hex::Histogram& h) { return nlohmann::json{{"edges", h.edges}, {"counts", h.counts}}; };
  nlohmann::json j;
  j["hexes"] = s.hexes;
  j["inverted"] = s.inverted;
  j["degenerate"] = s.degenerate;
  j["min_scaled_jacobian"] = s.min_scaled_jacobian;
  j["avg_scaled_jacobian"] = s.mean_scaled_jacobian;
  j["avg_condition"] = s.mean_condition;
  j["max_condition"] = s.max_condition;
  j["infinite_condition"] = s.infinite_condition;
  j["histogram"] = {{"scaled_jacobian", histogram(s.scaled_jacobian_histogram)},
                    {"condition", histogram(s.condition_histogram)}};
  j["worst_hexes"] = s.worst_hexes;
  j["verdict"] = {{"min_scaled_jacobian", s.verdict_min_scaled_jacobian},
                  {"avg_scaled_jacobian", s.verdict_mean_scaled_jacobian},
                  {"avg_condition", s.verdict_mean_condition},
                  {"max_condition", s.verdict_max_condition},
                  {"inverted", s.verdict_inverted}};
  return j;
}

nlohmann::json hex_result_json(const hex::MeshComponentResult& r, bool timings) {
  nlohmann::json j;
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
  if (!r.stats.split_failure.empty()) j["split_failure"] = r.stats.split_failure;
  if (!r.stats.lemma5_retry.empty()) j["lemma5_retry"] = r.stats.lemma5_retry;
  if (!r.stats.valence_retry.empty()) j["valence_retry"] = r.stats.valence_retry;
  if (!r.stats.valence_quality.empty()) {
    j["valence_quality_retry"] = {{"result", r.stats.valence_quality},
                                  {"kept", r.stats.valence_quality_kept},
                                  {"first_min_scaled_jacobian", r.stats.valence_quality_min_sj}};
  }
  j["quality"] = quality_json(r.quality);
  j["smoothing"] = {{"untangled", r.stats.smoothing.untangled},
                    {"inverted_before", r.stats.smoothing.inverted_before},
                    {"min_scaled_jacobian_before", r.stats.smoothing.min_sj_before}};
  if (timings) {
    j["seconds"] = {{"search", r.stats.search_seconds},
                    {"build", r.stats.build_seconds},
                    {"check", r.stats.check_seconds},
                    {"split", r.stats.split_seconds},
                    {"smooth", r.stats.smooth_seconds}};
  }
  return j;
}

hex::Scheme lemma5_scheme(const SurfaceMesh& coarse, const surface::RefineResult& rr, const hex::SearchOptions& search,
                          const std::string& name, nlohmann::json* report, bool warn) {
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
  nlohmann::json j = {{"found", sr.scheme.has_value()}, {"states", sr.stats.states}};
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
    j["reason"] = sr.failure;
    for (std::uint32_t c = 0; c < chords.chords.size(); ++c) coarse_order.push_back(c);
  }
  if (report) *report = j;
  for (std::uint32_t c : coarse_order) {
    const auto& [u, v] = rr.order.chords[rr.order.inserted + c];
    s.order.push_back({u, v});
  }
  return s;
}

ComponentOutcome process_component(const SurfaceComponent& c, const std::string& source, const Job& job, int group) {
  ComponentOutcome out;
  nlohmann::json& j = out.json;
  j["name"] = c.name;
  j["source"] = source;
  const TopologyReport topo = check_topology(c.mesh);
  j["input"] = {{"vertices", c.mesh.num_vertices()}, {"edges", c.mesh.num_edges()}, {"faces", c.mesh.num_faces()},
                {"euler_characteristic", topo.euler}, {"genus", topo.genus}};
  const std::string who = "component '" + c.name + "'";
  if (topo.genus != 0) {
    throw InputError(source, 0, who + " has genus " + std::to_string(topo.genus) + "; only balls (genus 0) are supported");
  }
  if (topo.non_simple) throw InputError(source, 0, who + ": " + *topo.non_simple);
  const bool quads = all_quads(c.mesh);
  if (!job.surface.modify) {
    // The surface is prescribed: it must be hex-meshable as it is.
    for (FaceId f : c.mesh.faces()) {
      if (c.mesh.valence(f) != 4) {
        throw InputError(source, c.face_line[f.idx()],
                         who + ": face has " + std::to_string(c.mesh.valence(f)) +
                             " sides; quads are required when stages.surface.modify is false");
      }
    }
    if (c.mesh.num_faces() % 2 != 0) {
      throw InputError(source, 0, who + " has " + std::to_string(c.mesh.num_faces()) +
                                      " quads: a ball with an odd number of quads has no hexahedral mesh");
    }
    if (topo.not_3connected) throw InputError(source, 0, who + ": " + *topo.not_3connected);
    if (compute_chords(c.mesh).self_intersecting() > 0) {
      throw InputError(source, 0, who + " has self-intersecting chords; they can only be removed by changing the "
                                        "surface (stages.surface.modify is false)");
    }
    if (job.density.type != "keep") throw JobError("/density", "a density other than keep changes the surface, but stages.surface.modify is false");
  }
  if (quads && topo.not_3connected) throw InputError(source, 0, who + ": " + *topo.not_3connected);
  if (quads) j["chords_before"] = chord_summary(c.mesh);

  SurfaceMesh mesh = c.mesh;
  std::optional<hex::Scheme> lemma5;
  nlohmann::json surf = nlohmann::json::object();
  const surface::DensityField field = density_field(job.density, c.mesh);
  // The surface stage with the stage options of `sjob`: sets mesh, lemma5 and surf (and, for an
  // input that is not all quads, j["chords_before"]). Throws MeshingError.
  const auto surface_stage = [&](const Job& sjob) {
      // Pass 0 may sparsify approximately (curved regions too, refine's points put back on the input,
      // surface/project.h); if that folds a quad, pass 1 repeats the stage with the exact sparsification.
      bool approximate = sjob.surface.sparsify_tolerance > 0;
      std::string refused;  // why an approximation was not used
      for (int pass = 0;; ++pass) {
        mesh = c.mesh;
        surf = nlohmann::json::object();
        // §3.4: with a refinement coming, coplanar faces may be merged first (surface/sparsify.h).
        // "auto" does so for a quad input with self-intersecting chords when the quadrangulated
        // sparsified mesh is smaller than the cancelled input, and for an input with other faces
        // when it is smaller than the input quadrangulated.
        bool sparsify = false;
        std::optional<surface::SparsifyResult> sparse;   // kept for putting refined points back
        std::optional<SurfaceMesh> triangles;            // the sparse triangles, for pairing them (surface/pair.h)
        std::optional<surface::CancelResult> cancelled;  // auto's comparison, reused when it keeps the input
        const auto candidate = [&] { return !quads || compute_chords(c.mesh).self_intersecting() > 0; };
        if (!field.keep && (sjob.surface.sparsify == "always" || (sjob.surface.sparsify == "auto" && candidate()))) {
          surface::SparsifyOptions so;
          so.name = c.name;
          so.plane_angle_deg = sjob.surface.plane_angle;
          so.min_angle_deg = sjob.surface.sparsify_min_angle;
          if (approximate) {
            so.target_size = [&field](const Vec3& p, int g) { return field.size_at(p, g); };
            so.tolerance = sjob.surface.sparsify_tolerance;
            so.max_edge = sjob.surface.sparsify_max_edge;
            so.sharp_angle_deg = sjob.surface.sharp_angle;
          }
          surface::SparsifyResult sr = surface::sparsify(mesh, so);
          if (approximate && sjob.surface.remesh > 0) {
            // The sparse triangles remeshed at a length made for the size (surface/remesh.h).
            surface::RemeshOptions ro;
            ro.name = c.name;
            ro.length = sjob.surface.remesh;
            ro.tolerance = sjob.surface.sparsify_tolerance;
            const surface::RemeshStats rs = surface::remesh_sparse(sr, so.target_size, ro);
            surf["remesh"] = {{"length", ro.length}, {"vertices_before", rs.vertices_before}, {"triangles_before", rs.triangles_before},
                              {"vertices", rs.vertices}, {"triangles", rs.triangles}, {"corners", rs.corners},
                              {"splits", rs.splits}, {"collapses", rs.collapses}, {"flips", rs.flips}, {"moves", rs.moves}, {"repairs", rs.repairs},
                              {"min_angle", rs.min_angle_deg}, {"max_off_input", rs.max_off_input}};
            if (sjob.output.timings) surf["remesh"]["seconds"] = rs.seconds;
            sr.stats.triangles = rs.triangles;
            sr.stats.vertices = rs.vertices;
            sr.stats.min_angle_deg = rs.min_angle_deg;
          }
          const std::size_t sparse_quads = 3 * sr.stats.triangles;
          std::size_t other_quads = 0;
          if (sjob.surface.sparsify == "always") {
            sparsify = true;
          } else if (!quads) {
            for (FaceId f : mesh.faces()) other_quads += mesh.valence(f);  // quadrangulate: one quad per corner
            sparsify = sparse_quads < other_quads;
          } else {
            surface::CancelOptions co;
            co.name = c.name;
            cancelled = surface::cancel_self_intersections(mesh, co);
            other_quads = cancelled->stats.quads_after;
            sparsify = sparse_quads < other_quads;
            if (sparsify) cancelled.reset();
          }
          surf["sparsify"] = {{"used", sparsify}, {"vertices_before", sr.stats.input_vertices},
                              {"faces_before", sr.stats.input_faces}, {"vertices", sr.stats.vertices},
                              {"triangles", sr.stats.triangles}, {"coarse_quads", sparse_quads},
                              {"removed", sr.stats.removed}, {"flips", sr.stats.flips},
                              {"min_angle", sr.stats.min_angle_deg}, {"area_change", sr.stats.area_change},
                              {"volume_change", sr.stats.volume_change}, {"approximated", sr.stats.approximated},
                              {"max_deviation", sr.stats.max_deviation},
                              {"detour", {{"removed", sr.stats.detour_removed}, {"put_back", sr.stats.put_back}}}};
          if (!refused.empty()) surf["sparsify"]["approximation_refused"] = refused;
          if (other_quads > 0) surf["sparsify"]["coarse_quads_without"] = other_quads;
          if (sjob.output.timings) surf["sparsify"]["seconds"] = sr.stats.seconds;
          if (sparsify) {
            spdlog::info("{}: sparsified {} faces to {} triangles ({} of {} vertices kept, {} removals moved the surface by "
                         "at most {:.3g}, smallest angle {:.1f} deg)",
                         c.name, sr.stats.input_faces, sr.stats.triangles, sr.stats.vertices, sr.stats.input_vertices,
                         sr.stats.approximated, sr.stats.max_deviation, sr.stats.min_angle_deg);
            mesh = sr.mesh;
            triangles = sr.mesh;
            if (approximate) sparse = std::move(sr);
          } else {
            spdlog::info("{}: not sparsified: {} coarse quads, {} without", c.name, sparse_quads, other_quads);
          }
        }
        if (!quads || sparsify) {
          surface::QuadrangulateOptions qo;
          qo.name = c.name;
          qo.shaped_triangles = sparsify;  // its triangles can be long: spokes to the circumcentre keep right angles
          surface::QuadrangulateResult q = surface::quadrangulate(mesh, qo);
          surf["quadrangulate"] = {{"triangles", q.stats.input_triangles}, {"polygons", q.stats.input_polygons},
                                   {"quads", q.stats.output_quads}};
          if (!quads) j["chords_before"] = chord_summary(q.mesh);  // a quad input's own chords stay the "before"
          mesh = std::move(q.mesh);
        }
        bool collapsed = false;
        if (field.keep && quads && sjob.surface.cancel != "split" && compute_chords(mesh).self_intersecting() > 0) {
          // Kept at its density, a quad surface loses its self-crossings by diagonal collapses
          // (surface/collapse.h); §3.1 below doubles the chords that still cross themselves.
          surface::CollapseOptions lo;
          lo.name = c.name;
          lo.sharp_angle_deg = sjob.surface.sharp_angle;
          surface::CollapseResult col = surface::collapse_self_crossings(mesh, lo);
          const surface::CollapseStats& cs = col.stats;
          surf["collapse"] = {{"self_crossings_before", cs.self_crossings_before}, {"self_crossings_after", cs.self_crossings_after},
                              {"collapses", cs.collapses}, {"splitting", cs.splitting}, {"refused", cs.refused},
                              {"quads_before", cs.quads_before}, {"quads_after", cs.quads_after}, {"moved", cs.moved},
                              {"min_corner_sine", cs.min_corner_sine}};
          if (sjob.output.timings) surf["collapse"]["seconds"] = cs.seconds;
          spdlog::info("{}: {} diagonal collapses removed {} of {} self-crossings ({} -> {} quads)", c.name, cs.collapses,
                       cs.self_crossings_before - cs.self_crossings_after, cs.self_crossings_before, cs.quads_before, cs.quads_after);
          mesh = std::move(col.mesh);
          collapsed = true;
        }
        surface::CancelOptions co;
        co.name = c.name;
        // After collapses, §3.1 doubles only the chords still crossing themselves ("collapse"), or splits all ("collapse_split").
        co.only_self_intersecting = collapsed && sjob.surface.cancel == "collapse";
        surface::CancelResult cr = cancelled ? std::move(*cancelled) : surface::cancel_self_intersections(mesh, co);
        surf["cancel"] = {{"crossings_cancelled", cr.stats.crossings_cancelled},
                          {"self_intersecting_before", cr.stats.self_intersecting_before},
                          {"self_intersecting_after", cr.stats.self_intersecting_after},
                          {"split", cr.stats.split}, {"only_self_intersecting", co.only_self_intersecting}};
        if (cr.stats.split) {
          spdlog::info("{}: cancelled {} self-crossings ({} -> {} quads)", c.name, cr.stats.crossings_cancelled,
                       cr.stats.quads_before, cr.stats.quads_after);
          // A quadrangulated triangle mesh has simple chords (one around each triangle vertex).
          if (sparse) throw std::logic_error("pipeline invariant 'a sparsified coarse mesh has simple chords' broken");
        }
        mesh = std::move(cr.mesh);
        if (field.keep) {
          // Said before the search, which can take many minutes to fail on such a surface.
          if (cr.stats.split && sjob.hex.enabled) {
            spdlog::warn("{}: kept at its own density, the split surface has no Lemma 5 scheme, so the hex stage's search may "
                         "fail; a refinement (--size or --input-density) has one",
                         c.name);
          }
          break;
        }
        surface::RefineResult rr = surface::refine(mesh, field, refine_options(sjob, c.name));
        surf["refine"] = {{"coarse_quads", rr.stats.coarse_quads}, {"quads", rr.stats.quads},
                          {"matching_cost", rr.stats.matching_cost}, {"canonical_cycles", rr.stats.canonical_cycles},
                          {"turning_cycles", rr.stats.turning_cycles}, {"paths", rr.stats.paths},
                          {"path_splits", rr.stats.path_splits}, {"chords_frozen", rr.stats.chords_frozen},
                          {"straight_retries", rr.stats.straight_retries}, {"fallback_used", rr.stats.fallback_used},
                          {"uniform", uniform_summary(rr.stats, sjob)}};
        if (rr.stats.fallback_used) surf["refine"]["fallback_reason"] = rr.stats.fallback_reason;
        if (sjob.output.timings) {
          surf["refine"]["seconds"] = {{"model", rr.stats.seconds_model}, {"matching", rr.stats.seconds_matching},
                                       {"decomposition", rr.stats.seconds_decomposition},
                                       {"layout", rr.stats.seconds_layout}, {"checks", rr.stats.seconds_checks}};
        }
        if (sparse) {
          // The refined points on the approximate coarse surface go back onto the input, by region,
          // and are smoothed on it.
          const surface::ProjectStats ps =
              surface::project_refinement(rr.mesh, rr.coarse_face, mesh, rr.subdivisions, surface::split_on_input(mesh, *sparse), *sparse,
                                          sjob.surface.smooth_sweeps);
          surf["project"] = {{"moved", ps.moved}, {"on_features", ps.on_features}, {"max_move", ps.max_move},
                             {"folded_before", ps.folded_before}, {"folded_quads", ps.folded_quads},
                             {"smoothing_moves", ps.smoothing_moves},
                             {"min_corner_sine_before", ps.min_corner_before}, {"min_corner_sine", ps.min_corner_after}};
          // Quads the layout made non-convex on the coarse surface are there without it too; a
          // fold that putting back adds is refused.
          if (ps.folded_quads > ps.folded_before) {
            if (pass > 0) throw std::logic_error("pipeline invariant 'the exact pass does not approximate' broken");
            refused = "refined quads folded when put back on the input: " + std::to_string(ps.folded_quads) + " (" +
                      std::to_string(ps.folded_before) + " before)";
            spdlog::warn("{}: the approximate sparsification is not used: {}; sparsifying exactly", c.name, refused);
            approximate = false;
            continue;
          }
        }
        if (sjob.hex.enabled) {
          lemma5 = lemma5_scheme(mesh, rr, hex_options(sjob.hex, c.name, group).scheme.search, c.name, &surf["coarse_scheme"]);
        }
        // The split of the sparse triangles, kept for coarsening it by chord collapses below.
        std::optional<SurfaceMesh> split_coarse;
        if (sparse && sjob.surface.coarsen) split_coarse = std::move(mesh);
        mesh = std::move(rr.mesh);
        surf["edge_length_over_target"] = length_ratio_summary(mesh, field);
        // A candidate replaces the refinement: its surface, its Lemma 5 scheme (reported in its
        // `entry`) and its fit.
        const auto take = [&](CoarseCandidate& cand, const nlohmann::json& entry) {
          mesh = std::move(cand.rr.mesh);
          if (sjob.hex.enabled) {
            lemma5 = std::move(cand.lemma5);
            surf["coarse_scheme"] = entry["coarse_scheme"];
          }
          surf["edge_length_over_target"] = cand.length;
        };
        bool merged_used = false;
        if (triangles && sjob.surface.merge) {
          // The sparse triangles merged into polygons before the split (surface/merge.h): used when
          // a merge is left and its edges fit the density better.
          surface::MergeOptions mo;
          mo.plane_angle_deg = sjob.surface.plane_angle;
          const surface::MergeResult mr = surface::merge_coplanar(*triangles, sparse ? sparse->feature_edge : std::vector<char>{}, mo);
          nlohmann::json mj = {{"merges", mr.stats.merges},
                               {"merges_before_split_back", mr.stats.merges_first},
                               {"polygons", mr.stats.polygons},
                               {"split_back", mr.stats.split_back},
                               {"split_rounds", mr.stats.split_rounds},
                               {"gave_up", mr.stats.gave_up},
                               {"max_sides", mr.stats.max_sides},
                               {"min_split_sine", mr.stats.min_split_sine},
                               {"used", false}};
          if (sjob.output.timings) mj["seconds"] = mr.stats.seconds;
          std::optional<CoarseCandidate> m2;
          if (mr.stats.merges == 0) {
            mj["unused"] = "no merge keeps every chord simple";
          } else {
            const double split_fit = surf["edge_length_over_target"]["mean_abs_log"].get<double>();
            // A gain of less than 5 % is not worth a coarse mesh with no theorem behind its scheme search.
            m2 = refine_merged(mr, *triangles, sparse ? &*sparse : nullptr, field, job, c.name, group, kClearGain * split_fit, mj);
            if (m2) {
              spdlog::info("{}: merged {} sparse triangles into {} polygons ({} split back), refined to {} quads: mean "
                           "|log(length / target)| {:.3f} against {:.3f} unmerged",
                           c.name, triangles->num_faces(), mr.stats.polygons, mr.stats.split_back, m2->rr.mesh.num_faces(),
                           m2->length["mean_abs_log"].get<double>(), split_fit);
              mj["used"] = merged_used = true;
              mj["unmerged_mean_abs_log"] = split_fit;
              take(*m2, mj);
            }
          }
          surf["merge"] = mj;
        }
        if (triangles && sjob.surface.coarse != "split") {
          // The sparse triangles paired instead of split (surface/pair.h): used when its edges fit
          // the density better ("auto") or whenever it works ("pair").
          nlohmann::json pr;
          std::optional<CoarseCandidate> paired;
          const double split_fit = surf["edge_length_over_target"]["mean_abs_log"].get<double>();
          const double to_beat = sjob.surface.coarse == "pair" ? std::numeric_limits<double>::infinity() : split_fit;
          try {
            paired = refine_paired(*triangles, sparse ? &*sparse : nullptr, field, job, c.name, group, to_beat, pr);
          } catch (const MeshingError& e) {
            pr["unused"] = e.what();
          }
          nlohmann::json choice = {{"split_mean_abs_log", merged_used ? surf["merge"]["unmerged_mean_abs_log"].get<double>() : split_fit}};
          if (merged_used) choice["merged_mean_abs_log"] = split_fit;
          const bool use = paired.has_value();
          if (paired) choice["pair_mean_abs_log"] = paired->length["mean_abs_log"].get<double>();
          choice["used"] = use ? "pair" : merged_used ? "merged" : "split";
          if (use && merged_used) {
            surf["merge"]["used"] = false;
            surf["merge"]["unused"] = "the pairs fit better";
          }
          if (use) {
            spdlog::info("{}: paired {} triangles into {} quads ({} alone), refined to {} quads: mean |log(length / target)| "
                         "{:.3f} against {:.3f} split",
                         c.name, pr["triangles"].get<std::size_t>(), pr["quads"].get<std::size_t>(),
                         pr["alone"].get<std::size_t>(), paired->rr.mesh.num_faces(), choice["pair_mean_abs_log"].get<double>(),
                         split_fit);
            take(*paired, pr);
          } else {
            spdlog::debug("{}: the paired triangles are not used ({})", c.name,
                          pr.contains("unused") ? pr["unused"].get<std::string>() : "the split fits better");
          }
          surf["coarse"] = choice;
          surf["pair"] = pr;
        }
        if (split_coarse && surf["edge_length_over_target"]["median"].get<double>() < 0.8) {
          // Edges still short: the split coarsened by chord collapses (surface/coarsen.h), used when it
          // fits the density at least 5 % better than what was chosen.
          nlohmann::json cj;
          std::optional<CoarseCandidate> coarsened;
          const double fit = surf["edge_length_over_target"]["mean_abs_log"].get<double>();
          try {
            coarsened = refine_coarsened(*split_coarse, *sparse, field, sjob, c.name, group, kClearGain * fit, cj);
          } catch (const MeshingError& e) {
            cj["unused"] = e.what();
          }
          if (coarsened) {
            // Fewer, larger coarse quads can turn sharper: the same guard as the passes below.
            const double sine = min_corner_sine(coarsened->rr.mesh), current = min_corner_sine(mesh);
            cj["refined_min_corner_sine"] = sine;
            cj["replaced_min_corner_sine"] = current;
            if (sine < kSineKept * current) {
              cj["unused"] = "its smallest corner sine is lower";
              coarsened.reset();
            }
          }
          cj["used"] = coarsened.has_value();
          if (coarsened) {
            spdlog::info("{}: coarsened the split by {} chord collapses ({} -> {} coarse quads), refined to {} quads: mean "
                         "|log(length / target)| {:.3f} against {:.3f}",
                         c.name, cj["collapses"].get<std::size_t>(), cj["quads_before"].get<std::size_t>(),
                         cj["quads_after"].get<std::size_t>(), coarsened->rr.mesh.num_faces(),
                         coarsened->length["mean_abs_log"].get<double>(), fit);
            cj["replaced_mean_abs_log"] = fit;
            take(*coarsened, cj);
            if (surf.contains("coarse")) surf["coarse"]["used"] = "coarsened";
            if (surf.contains("merge") && surf["merge"]["used"].get<bool>()) {
              surf["merge"]["used"] = false;
              surf["merge"]["unused"] = "the coarsened split fits better";
            }
          }
          surf["coarsen"] = cj;
        }
        break;
      }
  };
  try {
    surface_stage(job);
    // The stage once more with other sparsification options (`ajob`) when its edges came out
    // short: used when its edges fit the density better than what it would replace (mean
    // |log(length / target)| below `gain` times that one's) and its smallest corner sine is at least 0.8 × that one's (a looser approximation can fold
    // the refined quads on the input, thinner sparse triangles make thinner kites). The report
    // goes to surf[key], with the values of what it was compared with (`first_*`).
    Job best_job = job;
    std::vector<std::pair<std::string, nlohmann::json>> alt_reports;  // of the passes before, kept in the surface report
    const auto alternative = [&](const Job& ajob, const std::string& key, nlohmann::json report, const std::string& what, double gain) {
      SurfaceMesh first_mesh = mesh;
      std::optional<hex::Scheme> first_lemma5 = lemma5;
      nlohmann::json first_surf = surf;
      const nlohmann::json first_before = j.contains("chords_before") ? j["chords_before"] : nlohmann::json();
      const double first_fit = surf["edge_length_over_target"]["mean_abs_log"].get<double>();
      const double first_sine = min_corner_sine(mesh);
      report["used"] = false;
      report["first_mean_abs_log"] = first_fit;
      report["first_min_corner_sine"] = first_sine;
      bool use = false;
      try {
        surface_stage(ajob);
        const double fit = surf["edge_length_over_target"]["mean_abs_log"].get<double>(), sine = min_corner_sine(mesh);
        report["mean_abs_log"] = fit;
        report["min_corner_sine"] = sine;
        use = fit < gain * first_fit && sine >= kSineKept * first_sine;
        if (!use) {
          report["unused"] = fit < gain * first_fit ? "its smallest corner sine is lower"
                             : gain < 1            ? "its edges fit the density less than 5 % better"
                                                   : "its edges fit the density no better";
        }
      } catch (const MeshingError& e) {
        report["unused"] = e.what();
      }
      if (use) {
        spdlog::info("{}: sparsified again with {}: mean |log(length / target)| {:.3f} against {:.3f}", c.name, what,
                     report["mean_abs_log"].get<double>(), first_fit);
        report["used"] = true;
        best_job = ajob;
      } else {
        mesh = std::move(first_mesh);
        lemma5 = std::move(first_lemma5);
        surf = std::move(first_surf);
        if (!first_before.is_null()) j["chords_before"] = first_before;
      }
      alt_reports.emplace_back(key, report);
      for (const auto& [k, r] : alt_reports) surf[k] = r;
    };
    const auto short_edges = [&] {
      return surf.contains("sparsify") && surf["sparsify"]["used"].get<bool>() && surf["edge_length_over_target"]["median"].get<double>() < 0.8;
    };
    const double alt = job.surface.sparsify_tolerance_alt;
    if (alt > 0 && alt != job.surface.sparsify_tolerance && short_edges() && surf["sparsify"]["approximated"].get<std::size_t>() > 0 &&
        !surf["sparsify"].contains("approximation_refused")) {
      // Curved regions were coarsened and the edges came out short: the other tolerance.
      Job ajob = job;
      ajob.surface.sparsify_tolerance = alt;
      alternative(ajob, "tolerance_alt", {{"tolerance", alt}}, "tolerance " + std::to_string(alt).substr(0, 4), kClearGain);
    }
    const double angle_alt = job.surface.sparsify_min_angle_alt;
    if (angle_alt > 0 && angle_alt < best_job.surface.sparsify_min_angle && short_edges()) {
      // The sparse triangles are bounded by the smallest angle they may have: smaller ones, so
      // fewer, larger triangles. The last try against short edges: any gain in the fit is taken
      // (the corner-sine guard still holds).
      Job ajob = best_job;
      ajob.surface.sparsify_min_angle = angle_alt;
      alternative(ajob, "min_angle_alt", {{"min_angle", angle_alt}}, "smallest angle " + std::to_string(angle_alt).substr(0, 4) + " deg",
                  1.0);
    }
    if (job.surface.remesh == 0 && job.surface.sparsify_tolerance > 0) {
      // The sparse triangles are about as fine as the input (surface/remesh.h): remeshed at
      // lengths made for the size, with the job's sharp angle and with a larger one (the facets
      // of a coarsely drawn cylinder are then no feature lines). Any gain is taken, as above.
      // The second sharp angle only when it makes other input edges feature lines (else both
      // passes would be the same).
      std::vector<double> sharp{job.surface.sharp_angle};
      if (surface::sharp_edges(c.mesh, job.surface.remesh_sharp_angle) != surface::sharp_edges(c.mesh, job.surface.sharp_angle)) {
        sharp.push_back(job.surface.remesh_sharp_angle);
      }
      int k = 0;
      for (double length : job.surface.remesh_alt) {
        for (double angle : sharp) {
          if (!short_edges()) continue;
          Job ajob = best_job;
          ajob.surface.remesh = length;
          ajob.surface.sharp_angle = angle;
          alternative(ajob, "remesh_alt_" + std::to_string(k++), {{"length", length}, {"sharp_angle", angle}},
                      fmt::format("remeshing at {:g} x the size, sharp angle {:g} deg", length, angle), 1.0);
        }
      }
    }
  } catch (const MeshingError& e) {
    out.failed = true;
    j["surface"] = surf;
    j["status"] = "failed";
    j["failure"] = {{"stage", e.stage()}, {"reason", e.what()}};
    spdlog::error("{}", e.what());
    out.surface = std::move(mesh);
    return out;
  }
  j["surface"] = surf;
  j["quads"] = mesh.num_faces();
  j["vertices"] = mesh.num_vertices();
  j["chords"] = chord_summary(mesh);
  spdlog::info("{}: {} quads, {} chords, {} self-intersecting", c.name, mesh.num_faces(), j["chords"]["count"].get<std::size_t>(),
               j["chords"]["self_intersecting"].get<std::size_t>());
  j["status"] = "surface ok";
  // A hex-stage failure on a collapsed surface is followed by the next cancel attempt (below).
  const auto another_attempt = [&] { return job.surface.cancel != "split" && surf.contains("collapse"); };
  if (job.hex.enabled) {
    try {
      out.hex = hex::mesh_component(mesh, hex_options(job.hex, c.name, group), lemma5);
      j["hex"] = hex_result_json(*out.hex, job.output.timings);
      j["status"] = "meshed";
      spdlog::info("{}: {} hexes, min scaled Jacobian {:.3f}", c.name, out.hex->mesh.hexes.size(),
                   out.hex->quality.min_scaled_jacobian);
    } catch (const MeshingError& e) {
      out.failed = true;
      j["hex"] = {{"status", "failed"}, {"stage", e.stage()}, {"reason", e.what()}};
      j["status"] = "failed";
      j["failure"] = {{"stage", e.stage()}, {"reason", e.what()}};
      if (another_attempt()) {
        spdlog::warn("{}", e.what());  // the next cancel attempt follows (below)
      } else {
        spdlog::error("{}", e.what());
      }
      if (field.keep && surf.contains("cancel") && surf["cancel"]["crossings_cancelled"].get<std::size_t>() > 0) {
        // A refinement comes with an elimination scheme by construction (Lemma 5); keeping the
        // density of a cancelled surface does not.
        const std::string hint =
            "the surface had self-intersecting chords, so §3.1 split it and no Lemma 5 scheme exists; a refinement has "
            "one: density {\"type\": \"input\"} (hexcycle mesh --input-density) or a uniform size (--size) sparsifies "
            "and refines the input instead (its nodes are then not kept)";
        j["failure"]["hint"] = hint;
        spdlog::info("{}: {}", c.name, hint);
      }
    }
  }
  if (out.failed && another_attempt()) {
    // A collapsed surface is small but may have no scheme, or smooth badly, where a split one
    // meshes: after "collapse" (the chords left doubled) comes "collapse_split" (§3.1 on the
    // collapsed surface), then "split" (§3.1 on the input). Each attempt is reported.
    const std::string next = job.surface.cancel == "collapse" && surf.contains("cancel") &&
                                     surf["cancel"]["crossings_cancelled"].get<std::size_t>() > 0
                                 ? "collapse_split"
                                 : "split";
    spdlog::warn("{}: the collapsed surface did not mesh ({}); trying {}", c.name, j["failure"]["stage"].get<std::string>(),
                 next == "split" ? "§3.1's split of the input" : "§3.1's split of the collapsed surface");
    Job again = job;
    again.surface.cancel = next;
    ComponentOutcome second = process_component(c, source, again, group);
    nlohmann::json attempts = nlohmann::json::array();
    attempts.push_back({{"cancel", job.surface.cancel}, {"surface", surf["collapse"]}, {"failure", j["failure"]}});
    if (second.json.contains("cancel_attempts")) {
      for (const auto& a : second.json["cancel_attempts"]) attempts.push_back(a);
    }
    second.json["cancel_attempts"] = std::move(attempts);
    return second;
  }
  out.surface = std::move(mesh);
  return out;
}

}  // namespace hexcycle::io
