// A job as the JSON document that parse_job reads back to it: every key, defaults included.
#include <nlohmann/json.hpp>

#include "io/job.h"

namespace hexcycle::io {

namespace {

using nlohmann::json;

json shape_json(const ShapeParams& p) {
  if (p.name == "sphere") return {{"type", p.name}, {"cells", json::array({p.nx})}, {"size", json::array({p.sx})}};
  if (p.name == "cylinder")
    return {{"type", p.name}, {"cells", json::array({p.nx, p.ny, p.nz})}, {"size", json::array({p.sx, p.sz})}};
  if (p.name == "torus") return {{"type", p.name}, {"cells", json::array({p.nx, p.ny})}, {"size", json::array({p.sx, p.sy})}};
  if (p.name == "plate") return {{"type", p.name}, {"cells", json::array({p.nx, p.ny})}};
  return {{"type", p.name}, {"cells", json::array({p.nx, p.ny, p.nz})}, {"size", json::array({p.sx, p.sy, p.sz})}};
}

json density_json(const pipeline::DensitySpec& d) {
  json out = {{"type", pipeline::to_string(d.type)}};
  if (d.type == pipeline::DensityType::keep) return out;  // 'keep' takes no other key
  if (d.type == pipeline::DensityType::uniform) out["size"] = d.size;
  if (d.type == pipeline::DensityType::input) out["scale"] = d.scale;
  json groups = json::object();
  for (const auto& [g, size] : d.group_size) groups[std::to_string(g)] = size;
  out["groups"] = groups;
  json attractors = json::array();
  for (const surface::Attractor& a : d.attractors) {
    json j;
    if (a.kind == surface::Attractor::Kind::point) {
      j = {{"type", "point"}, {"center", json::array({a.a.x, a.a.y, a.a.z})}, {"radius", a.radius}};
    } else {
      j = {{"type", "box"}, {"min", json::array({a.a.x, a.a.y, a.a.z})}, {"max", json::array({a.b.x, a.b.y, a.b.z})}};
    }
    j["size"] = a.size;
    j["growth"] = a.growth;
    attractors.push_back(j);
  }
  out["attractors"] = attractors;
  return out;
}

json stages_json(const Job& job) {
  const pipeline::SurfaceOptions& s = job.options.surface;
  const pipeline::HexStageOptions& x = job.options.hex;
  const hex::HexOptions& m = x.mesh;
  json surface = {{"modify", s.modify},
                  {"sparsify", pipeline::to_string(s.sparsify)},
                  {"plane_angle", s.plane_angle},
                  {"sparsify_min_angle", s.sparsify_min_angle},
                  {"sparsify_tolerance", s.sparsify_tolerance},
                  {"sparsify_tolerance_alt", s.sparsify_tolerance_alt},
                  {"sparsify_min_angle_alt", s.sparsify_min_angle_alt},
                  {"sparsify_max_edge", s.sparsify_max_edge},
                  {"remesh", s.remesh},
                  {"remesh_alt", s.remesh_alt},
                  {"remesh_sharp_angle", s.remesh_sharp_angle},
                  {"sharp_angle", s.sharp_angle},
                  {"smooth_sweeps", s.smooth_sweeps},
                  {"cancel", pipeline::to_string(s.cancel)},
                  {"coarse", pipeline::to_string(s.coarse)},
                  {"merge", s.merge},
                  {"uniform", s.uniform},
                  {"coarsen", s.coarsen}};
  static const char* const kPillow[] = {"auto", "always", "never"};
  static const char* const kSplit[] = {"auto", "never"};
  static const char* const kBalance[] = {"grow", "exchange", "both"};
  json hexes = {{"enabled", x.enabled},
                {"sharp_angle", m.scheme.sharp_angle_deg},
                {"max_backtracks", m.scheme.max_backtracks},
                {"max_depth", m.scheme.max_depth},
                {"sweeps", m.scheme.sweeps},
                {"search_checks", m.scheme.combinatorial ? m.scheme.search.max_checks : 0},
                {"lookahead_checks", m.scheme.lookahead_max_faces == 0 ? 0 : m.scheme.lookahead_max_checks},
                {"smooth", m.embed.smooth},
                {"untangle_rounds", m.embed.smoothing.max_untangle_rounds},
                {"pillow", kPillow[static_cast<int>(m.pillow)]},
                {"pillow_retry_sj", m.pillow_retry_sj},
                {"valence_weight", m.scheme.valence_weight},
                {"valence_retry", x.valence_retry},
                {"valence_retry_sj", x.valence_retry_sj},
                {"split", kSplit[static_cast<int>(m.split)]},
                {"split_balance", kBalance[static_cast<int>(m.split_options.balance)]}};
  return {{"load", {{"fix_orientation", job.load.fix_orientation}}}, {"surface", surface}, {"hex", hexes}};
}

}  // namespace

nlohmann::json job_to_json(const Job& job) {
  json components = json::array();
  for (const ComponentSpec& c : job.components) {
    json j = {{"name", c.name}};
    if (c.shape) {
      j["shape"] = shape_json(*c.shape);
    } else {
      j["file"] = c.file;
    }
    j["groups"] = c.groups;
    components.push_back(j);
  }
  const OutputSpec& o = job.output;
  return {{"name", job.name},
          {"components", components},
          {"density", density_json(job.options.density)},
          {"stages", stages_json(job)},
          {"output",
           {{"directory", o.directory},
            {"surface", o.surface_formats},
            {"hex", o.hex_formats},
            {"report", o.report},
            {"timings", o.timings},
            {"pictures", o.pictures}}},
          {"limits", {{"max_quads", job.options.limits.max_quads}, {"max_hexes", job.options.limits.max_hexes}}}};
}

}  // namespace hexcycle::io
