#include "pipeline/component.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "core/chords.h"
#include "core/errors.h"
#include "core/handles.h"
#include "core/progress.h"
#include "core/topology.h"
#include "surface/handle_parity.h"

namespace hexcycle::pipeline {

namespace {

// The cancel modes in the order they are tried (component.h).
constexpr CancelMode kCancelLadder[] = {CancelMode::collapse, CancelMode::collapse_split, CancelMode::split};

// The mode after `mode` in kCancelLadder; collapse_split only when §3.1 cancelled crossings
// after the collapses (else it would make the same surface). Precondition: mode is not the last.
CancelMode next_cancel_mode(CancelMode mode, bool cancelled) {
  std::size_t k = 0;
  while (kCancelLadder[k] != mode) ++k;
  const CancelMode next = kCancelLadder[k + 1];
  return next == CancelMode::collapse_split && !cancelled ? CancelMode::split : next;
}

// The checks that need no stage: what no stage can repair, and with SurfaceOptions::modify false
// what none may. Throws InputError or JobError.
void check_input(const SurfaceMesh& mesh, const TopologyReport& topo, const ComponentInfo& info, const Options& options) {
  const std::string who = "component '" + info.name + "'";
  if (topo.non_simple) throw InputError(info.source, 0, who + ": " + *topo.non_simple);
  const bool quads = mesh.is_quad_mesh();
  if (!options.surface.modify) {
    // The surface is prescribed: it must be hex-meshable as it is.
    for (FaceId f : mesh.faces()) {
      if (mesh.valence(f) != 4) {
        const std::size_t line = f.idx() < info.face_line.size() ? info.face_line[f.idx()] : 0;
        throw InputError(info.source, line,
                         who + ": face has " + std::to_string(mesh.valence(f)) +
                             " sides; quads are required when stages.surface.modify is false");
      }
    }
    if (mesh.num_faces() % 2 != 0) {
      throw InputError(
          info.source, 0,
          who + " has " + std::to_string(mesh.num_faces()) + " quads: a ball with an odd number of quads has no hexahedral mesh");
    }
    if (topo.not_3connected) throw InputError(info.source, 0, who + ": " + *topo.not_3connected);
    if (compute_chords(mesh).self_intersecting() > 0) {
      throw InputError(info.source, 0,
                       who +
                           " has self-intersecting chords; they can only be removed by changing the "
                           "surface (stages.surface.modify is false)");
    }
    if (options.density.type != DensityType::keep) {
      throw JobError("/density", "a density other than keep changes the surface, but stages.surface.modify is false");
    }
  }
  if (quads && topo.not_3connected) throw InputError(info.source, 0, who + ": " + *topo.not_3connected);
}

// The estimated output (limits.h) against options.limits. Throws InputError naming the
// estimate and the job key and flag that raise the limit.
void check_limits(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options,
                  const surface::DensityField& field) {
  const bool crossing = mesh.is_quad_mesh() && field.keep && compute_chords(mesh).self_intersecting() > 0;
  const SizeEstimate e = estimate_size(mesh, field, crossing);
  const std::string what =
      field.keep ? fmt::format("kept at its density, the surface becomes about {:.3g} quads", e.quads)
                 : fmt::format("the density asks for about {:.3g} quads (target sizes down to {:.3g})", e.quads, e.smallest_size);
  if (!(e.quads <= options.limits.max_quads)) {
    throw InputError(info.source, 0,
                     fmt::format("component '{}': {}: more than the limit of {:.3g} quads (job key limits.max_quads, "
                                 "flag --max-quads)",
                                 info.name, what, options.limits.max_quads));
  }
  if (options.hex.enabled && !(e.hexes <= options.limits.max_hexes)) {
    throw InputError(info.source, 0,
                     fmt::format("component '{}': {}, about {:.3g} hexes: more than the limit of {:.3g} hexes (job key "
                                 "limits.max_hexes, flag --max-hexes)",
                                 info.name, what, e.hexes, options.limits.max_hexes));
  }
}

// The ball of a solid with handles (hex/handle_cut.h): when the surface may change (`modify`) and
// a cutting cycle or the quad count is odd, chords doubled to make them even
// (surface/handle_parity.h); then the cutting cycles by the §4.1 edge costs, the cut and the report.
// Throws what cutting_cycles and cut_open throw.
hex::HandleCut cut_handles(SurfaceMesh& surface, const hex::HexOptions& options, bool modify, const std::string& name,
                           HandleReport& report) {
  const auto t0 = std::chrono::steady_clock::now();
  if (modify) {
    surface::AssemblyParityFix fix = surface::even_handles(surface::single_region(surface));
    if (fix.doubled > 0) {
      report.parity_doubled_chords = fix.doubled;
      report.parity_quads_before = surface.num_faces();
      surface = SurfaceMesh::from_poly(fix.assembly.mesh);
      spdlog::info("{}: {} chords doubled so that every cycle bounding a disc inside is even ({} -> {} quads)", name, fix.doubled,
                   report.parity_quads_before, surface.num_faces());
    }
  }
  const std::vector<CuttingCycle> cycles = cutting_cycles(surface, hex::separator_edge_costs(surface, options.split_options));
  report.genus = genus(surface);
  hex::HandleCut cut = hex::cut_open(surface, compute_chords(surface), cycles);
  for (std::size_t k = 0; k < cycles.size(); ++k) report.cycles.push_back({cycles[k].cost, cut.discs[k]});
  report.ball_quads = cut.ball.num_faces();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("{}: genus {} cut open into a ball of {} quads", name, report.genus, cut.ball.num_faces());
  return cut;
}

// One attempt of the cancel ladder: the surface stage with `surface`'s options, then the hex stage.
ComponentResult run_attempt(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options,
                            const SurfaceOptions& surface, const surface::DensityField& field) {
  ComponentResult out;
  // A surface with handles is meshed through its cut-open ball, which has no Lemma 5 order.
  const SchemeNeeds needs{options.hex.enabled && genus(mesh) == 0, options.hex.mesh.scheme.search};
  progress::step(info.name + ": surface");
  out.surface = run_surface_stage(mesh, field, surface, needs, info.name);
  const SurfaceReport& report = out.surface.report;
  if (out.surface.failure) {
    out.status = ComponentStatus::failed;
    out.failure = out.surface.failure;
    spdlog::error("{}", out.failure->what);
    return out;
  }
  // A solid with handles: cut into a ball now, since its parity fix may change the surface.
  std::optional<hex::HandleCut> cut;
  if (options.hex.enabled && genus(out.surface.mesh) > 0) {
    try {
      cut = cut_handles(out.surface.mesh, options.hex.mesh, surface.modify, info.name, out.handles.emplace());
    } catch (const std::exception& e) {
      out.status = ComponentStatus::failed;
      out.failure = Failure::of(MeshingError(info.name, Stage::hex_handles, e.what()));
      spdlog::error("{}", out.failure->what);
      return out;
    }
  }
  const SurfaceMesh& final_surface = out.surface.mesh;
  out.chords = chord_counts(final_surface);
  spdlog::info("{}: {} quads, {} chords, {} self-intersecting", info.name, final_surface.num_faces(), out.chords->count,
               out.chords->self_intersecting);
  out.status = ComponentStatus::surface_ok;
  if (!options.hex.enabled) return out;
  HexStageOptions hex = options.hex;
  hex.mesh.component = info.name;
  hex.mesh.group = info.group;
  progress::step(info.name + ": hex");
  if (cut) hex.mesh.glue = &*cut;
  {
    const progress::Prefix in_component(info.name);
    out.hex = cut ? run_hex_stage(cut->ball, hex, std::nullopt) : run_hex_stage(final_surface, hex, out.surface.lemma5);
  }
  if (out.hex->mesh) {
    out.status = ComponentStatus::meshed;
    spdlog::info("{}: {} hexes, min scaled Jacobian {:.3f}", info.name, out.hex->mesh->mesh.hexes.size(),
                 out.hex->mesh->quality.min_scaled_jacobian);
    return out;
  }
  out.status = ComponentStatus::failed;
  out.failure = out.hex->failure;
  // A hex-stage failure on a collapsed surface is followed by the next cancel attempt.
  const bool another = surface.cancel != CancelMode::split && report.collapse;
  if (another) {
    spdlog::warn("{}", out.failure->what);
  } else {
    spdlog::error("{}", out.failure->what);
  }
  if (field.keep && report.cancel && report.cancel->stats.crossings_cancelled > 0) {
    // A refinement comes with an elimination scheme by construction (Lemma 5); keeping the
    // density of a cancelled surface does not.
    out.hint =
        "the surface had self-intersecting chords, so §3.1 split it and no Lemma 5 scheme exists; a refinement has "
        "one: density {\"type\": \"input\"} (hexcycle mesh --input-density) or a uniform size (--size) sparsifies "
        "and refines the input instead (its nodes are then not kept)";
    spdlog::info("{}: {}", info.name, out.hint);
  }
  return out;
}

}  // namespace

const char* to_string(ComponentStatus s) {
  switch (s) {
    case ComponentStatus::surface_ok: return "surface ok";
    case ComponentStatus::meshed: return "meshed";
    case ComponentStatus::failed: return "failed";
  }
  return "?";
}

void check_component(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options) {
  check_input(mesh, check_topology(mesh), info, options);
  check_limits(mesh, info, options, density_field(options.density, mesh));
}

ComponentResult run_component(const SurfaceMesh& mesh, const ComponentInfo& info, const Options& options) {
  const TopologyReport topo = check_topology(mesh);
  InputFacts facts{mesh.num_vertices(), mesh.num_edges(), mesh.num_faces(), topo.euler, topo.genus};
  check_input(mesh, topo, info, options);
  std::optional<ChordCounts> chords_before;
  if (mesh.is_quad_mesh()) chords_before = chord_counts(mesh);
  const surface::DensityField field = density_field(options.density, mesh);
  check_limits(mesh, info, options, field);
  std::vector<CancelAttempt> failed;
  SurfaceOptions surface = options.surface;
  for (;;) {
    ComponentResult r = run_attempt(mesh, info, options, surface, field);
    const SurfaceReport& report = r.surface.report;
    // A collapsed surface is small but may have no scheme, or smooth badly, where a split one
    // meshes: then the next mode.
    if (!(r.status == ComponentStatus::failed && r.hex && surface.cancel != CancelMode::split && report.collapse)) {
      r.input = facts;
      r.chords_before = report.chords_before ? report.chords_before : chords_before;
      r.cancel_attempts = std::move(failed);
      return r;
    }
    const CancelMode next = next_cancel_mode(surface.cancel, report.cancel && report.cancel->stats.crossings_cancelled > 0);
    spdlog::warn("{}: the collapsed surface did not mesh ({}); trying {}", info.name, to_string(r.failure->stage),
                 next == CancelMode::split ? "§3.1's split of the input" : "§3.1's split of the collapsed surface");
    failed.push_back({surface.cancel, *report.collapse, *r.failure, r.hint});
    surface.cancel = next;
  }
}

}  // namespace hexcycle::pipeline
