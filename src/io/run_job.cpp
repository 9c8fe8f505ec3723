#include "io/run_job.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>

#include <spdlog/fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/version.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/pictures.h"
#include "io/report_html.h"
#include "io/report_json.h"
#include "io/surface_io.h"
#include "pipeline/assembly.h"
#include "pipeline/component.h"

namespace hexcycle::io {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Removes `dir`'s "*.tmp.PID" files (AtomicFile's) whose process is gone: a kill during a write
// leaves one behind. O(entries).
void remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 == name.size()) continue;
    const std::string pid = name.substr(at + 5);
    if (pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == 0 || errno != ESRCH) continue;  // its writer may still run
    std::filesystem::remove(entry.path(), ec);
  }
}

// Removes the files run_job names after component `name` (NAME.surface.EXT, NAME.hex.EXT,
// NAME.surface.png) that this run will not write. O(formats).
void remove_old_outputs(const std::filesystem::path& dir, const std::string& name, const OutputSpec& out, bool meshed,
                        bool surface) {
  const auto asked = [](const std::vector<std::string>& formats, const std::string& f) {
    return std::find(formats.begin(), formats.end(), f) != formats.end();
  };
  std::error_code ec;
  for (const std::string f : {"obj", "vtk"}) {
    if (!asked(out.surface_formats, f)) std::filesystem::remove(dir / (name + ".surface." + f), ec);
  }
  for (const std::string f : {"vtk", "vtu", "msh", "mesh"}) {
    if (!meshed || !asked(out.hex_formats, f)) std::filesystem::remove(dir / (name + ".hex." + f), ec);
  }
  if (!out.pictures || !surface) std::filesystem::remove(dir / (name + ".surface.png"), ec);
}

struct Processed {
  std::string name;
  ComponentOutcome outcome;
  int assembly = -1;  // the index in `assemblies` of the assembly it is a region of
};

// An assembly after the pipeline: its glued mesh, its final surface with a group per region
// and per interface, and its report entry.
struct AssemblyDone {
  std::string name;
  std::optional<hex::HexMesh> mesh;
  PolyMesh surface;
  HexBoundary boundary;
  nlohmann::json json;
};

// The final quads of `a` once each: an outer face in its region's group (the region's tag), an
// interface face in a group of its own per pair of regions (tags after the largest region tag,
// named "A|B"), oriented outward of the region (of A). O(n log n).
PolyMesh assembly_surface(const Assembly& a) {
  PolyMesh out = a.mesh;
  out.group_names.clear();
  int top = 0;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    top = std::max(top, a.regions[r].tag);
    out.group_names.emplace_back(a.regions[r].tag, a.group_name(r));
  }
  std::map<std::pair<std::int32_t, std::int32_t>, int> pair_tag;
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto [r0, r1] = a.face_side[f];
    if (r1 >= 0) pair_tag.emplace(std::make_pair(std::min(r0, r1), std::max(r0, r1)), 0);
  }
  for (auto& [p, tag] : pair_tag) {
    tag = ++top;
    out.group_names.emplace_back(
        tag, a.group_name(static_cast<std::size_t>(p.first)) + "|" + a.group_name(static_cast<std::size_t>(p.second)));
  }
  // Each face outward of its region, an interface face of the first region of its pair, so that
  // assembly_from_groups reads the file back as this assembly.
  const std::vector<std::array<char, 2>> reversed = a.side_reversed();
  for (std::size_t f = 0; f < a.mesh.num_faces(); ++f) {
    const auto [r0, r1] = a.face_side[f];
    out.face_group[f] =
        r1 < 0 ? a.regions[static_cast<std::size_t>(r0)].tag : pair_tag.at(std::make_pair(std::min(r0, r1), std::max(r0, r1)));
    if (reversed[f][r1 < 0 || r0 < r1 ? 0 : 1]) out.flip_face(f);
  }
  return out;
}

// Components of the job (of files that are no assembly themselves) that share faces become the
// regions of one assembly each (core/assembly.h: points within a tolerance of 1e-7 × the
// diagonal of all components' box are one), named after the job; the rest stay as they are.
// Returns how many assemblies it appended to `models`. Throws InputError naming the files. O(n log n).
std::size_t join_touching(std::vector<LoadedModel>& models, const Job& job) {
  std::vector<std::pair<std::size_t, std::size_t>> where;  // (model, component) of each part
  std::vector<PolyMesh> polys;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t m = 0; m < models.size(); ++m) {
    if (models[m].assembly) continue;
    for (std::size_t c = 0; c < models[m].components.size(); ++c) {
      where.emplace_back(m, c);
      polys.push_back(models[m].components[c].mesh.to_poly());
      for (const Vec3& p : polys.back().points) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
    }
  }
  if (polys.size() < 2) return 0;
  const double tol = 1e-7 * norm(hi - lo);
  std::vector<const PolyMesh*> parts;
  for (const PolyMesh& p : polys) parts.push_back(&p);
  const std::vector<std::vector<std::uint32_t>> clusters = touching_parts(parts, tol);
  std::vector<std::vector<char>> taken(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) taken[m].assign(models[m].components.size(), 0);
  std::vector<LoadedModel> joined;
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    std::vector<const PolyMesh*> sub;
    std::vector<std::string> names;
    std::string source;
    for (std::uint32_t i : clusters[k]) {
      const auto [m, c] = where[i];
      sub.push_back(parts[i]);
      names.push_back(models[m].components[c].name);
      if (source.find(models[m].source) == std::string::npos) source += (source.empty() ? "" : " + ") + models[m].source;
      taken[m][c] = 1;
    }
    LoadedModel model;
    model.name = clusters.size() == 1 ? job.name : job.name + "#" + std::to_string(k);
    model.source = source;
    try {
      std::optional<Assembly> a = assembly_from_groups(merge_parts(sub, names, tol), model.name);
      if (!a) throw FormatError("the components share faces but form no assembly");
      for (std::size_t r = 0; r < a->regions.size(); ++r)
        a->regions[r].name = names[static_cast<std::size_t>(a->regions[r].tag - 1)];
      orient_assembly(*a, job.load.fix_orientation);
      model.components = region_components(*a);
      spdlog::info("{}: the components {} share faces: an assembly of {} regions, {} interface faces", model.name,
                   fmt::join(names, ", "), a->regions.size(), a->interface_faces());
      model.assembly = std::move(a);
    } catch (const FormatError& e) {
      throw InputError(source, e.line(), e.what());
    }
    joined.push_back(std::move(model));
  }
  if (joined.empty()) return 0;
  const std::size_t count = joined.size();
  std::vector<LoadedModel> kept;
  for (std::size_t m = 0; m < models.size(); ++m) {
    std::vector<SurfaceComponent> rest;
    for (std::size_t c = 0; c < models[m].components.size(); ++c) {
      if (!taken[m][c]) rest.push_back(std::move(models[m].components[c]));
    }
    if (rest.empty() && !models[m].components.empty()) continue;
    models[m].components = std::move(rest);
    kept.push_back(std::move(models[m]));
  }
  for (LoadedModel& j : joined) kept.push_back(std::move(j));
  models = std::move(kept);
  return count;
}

}  // namespace

ComponentOutcome process_component(const SurfaceComponent& c, const std::string& source, const pipeline::Options& options,
                                   int group, bool timings) {
  pipeline::ComponentResult r = pipeline::run_component(c.mesh, {c.name, source, c.face_line, group}, options);
  ComponentOutcome out;
  out.json = component_json(r, c.name, source, timings);
  out.failed = r.status == pipeline::ComponentStatus::failed;
  out.surface = std::move(r.surface.mesh);
  if (r.hex && r.hex->mesh) out.hex = std::move(r.hex->mesh);
  return out;
}

RunResult run_job(const Job& job) {
  RunResult result;
  std::vector<LoadedModel> models;
  const auto t_load = Clock::now();
  for (const ComponentSpec& spec : job.components) {
    LoadOptions lo;
    lo.fix_orientation = job.load.fix_orientation;
    lo.groups = spec.groups;
    if (spec.shape) {
      spdlog::info("{}: built-in {}", spec.name, spec.shape->name);
      models.push_back(build_model(spec.name, "shape:" + spec.shape->name, make_shape(*spec.shape), lo));
    } else {
      spdlog::info("{}: reading {}", spec.name, spec.file);
      models.push_back(load_model_file(spec.name, spec.file, lo));
    }
  }
  result.load_seconds = seconds_since(t_load);
  // Component names prefix their files: two equal names (a component `a#0` beside a file `a` of
  // several closed components, which become a#0, a#1, …) would write over each other.
  std::map<std::string, std::size_t> name_of;  // component name -> index of its job entry
  for (std::size_t k = 0; k < models.size(); ++k) {
    std::vector<std::string> names;
    for (const SurfaceComponent& c : models[k].components) names.push_back(c.name);
    if (models[k].assembly) names.push_back(models[k].name);  // its glued mesh's files
    for (const std::string& name : names) {
      const auto [it, fresh] = name_of.emplace(name, k);
      if (!fresh) {
        throw JobError((job.path.empty() ? "" : job.path + ":") + "/components/" + std::to_string(k) + "/name",
                       "the component name '" + name + "' is also the name of a component of /components/" +
                           std::to_string(it->second) + " (a file with several closed components gives NAME#0, NAME#1, …); " +
                           "names must be unique");
      }
    }
  }

  // Components of different entries that share faces: one assembly, whose files take the job's name.
  const std::size_t joined = join_touching(models, job);
  for (std::size_t k = models.size() - joined; k < models.size(); ++k) {
    if (name_of.count(models[k].name)) {
      throw JobError((job.path.empty() ? "" : job.path + ":") + "/name",
                     "the job name '" + models[k].name +
                         "' names the assembly of its components that share faces, and is also the name of a component");
    }
  }

  // What no stage can mesh, or the limits refuse, is refused before the first stage runs.
  {
    int group = 0;
    for (const LoadedModel& model : models) {
      if (model.assembly) continue;  // mesh_assembly checks its regions after its own steps
      for (const SurfaceComponent& c : model.components) {
        pipeline::check_component(c.mesh, {c.name, model.source, c.face_line, ++group}, job.options);
      }
    }
  }
  // Every stage on every component; bad input throws before anything is written.
  std::vector<Processed> done;
  std::vector<AssemblyDone> assemblies;
  // A meshed component's hexes and hex-stage seconds into the run's totals.
  const auto add_hex_figures = [&result](const ComponentOutcome& o) {
    if (!o.hex) return;
    const hex::HexStats& st = o.hex->stats;
    result.hexes += o.hex->mesh.hexes.size();
    result.search_seconds += st.search_seconds;
    result.build_seconds += st.build_seconds;
    result.check_seconds += st.check_seconds;
    result.smooth_seconds += st.smooth_seconds;
  };
  const auto t_stages = Clock::now();
  for (const LoadedModel& model : models) {
    if (model.assembly) {
      // The regions together (pipeline/assembly.h); each is reported as a component.
      pipeline::AssemblyResult ar = pipeline::mesh_assembly(*model.assembly, model.source, job.options);
      AssemblyDone ad;
      ad.name = model.name;
      ad.surface = assembly_surface(ar.final);
      for (std::size_t f = 0; f < ad.surface.num_faces(); ++f) {
        const auto q = ad.surface.face(f);
        ad.boundary.quads.push_back({q[0], q[1], q[2], q[3]});
        ad.boundary.quad_group.push_back(ad.surface.face_group[f]);
      }
      ad.boundary.group_names = ad.surface.group_names;
      nlohmann::json regions = nlohmann::json::array();
      for (std::size_t r = 0; r < ar.regions.size(); ++r) {
        pipeline::ComponentResult& cr = ar.regions[r];
        Processed p{model.components[r].name, {}, static_cast<int>(assemblies.size())};
        p.outcome.json = component_json(cr, p.name, model.source, job.output.timings);
        p.outcome.json["assembly"] = model.name;
        p.outcome.failed = cr.status == pipeline::ComponentStatus::failed;
        p.outcome.surface = std::move(cr.surface.mesh);
        if (cr.hex && cr.hex->mesh) p.outcome.hex = std::move(cr.hex->mesh);
        regions.push_back(p.name);
        result.failed += p.outcome.failed ? 1 : 0;
        add_hex_figures(p.outcome);
        done.push_back(std::move(p));
      }
      const pipeline::AssemblyStepsReport& st = ar.steps;
      ad.json = {
          {"name", model.name},
          {"source", model.source},
          {"regions", regions},
          {"input",
           {{"faces", st.faces_in}, {"interface_faces", st.interface_faces_in}, {"branching_edges", st.branching_edges_in}}},
          {"polygons_split", st.polygons_split},
          {"refine", {{"chord_classes", st.chord_classes}, {"min_count", st.min_count}, {"max_count", st.max_count}}},
          {"quads", st.quads},
          {"interface_quads", st.interface_quads},
          {"branching_edges", st.branching_edges},
          {"failed", ar.failed}};
      if (st.self_intersecting > 0) {
        ad.json["cancel"] = {{"self_intersecting", st.self_intersecting},
                             {"collapses", st.collapses},
                             {"self_intersecting_after_collapses", st.self_intersecting_after_collapses},
                             {"templates", st.cancel_templates},
                             {"closure_templates", st.cancel_templates - st.cancel_templates_initial},
                             {"rounds", st.cancel_rounds}};
      }
      if (ar.failure) {
        // A step of the whole assembly failed: no region was meshed.
        ad.json["failure"] = {{"stage", to_string(ar.failure->stage)}, {"reason", ar.failure->why}};
        result.failed += ar.regions.empty() ? model.components.size() : 0;
      }
      if (ar.mesh) ad.json["hexes"] = ar.mesh->hexes.size();
      if (ar.quality) ad.json["quality"] = quality_json(*ar.quality);
      result.quads += st.quads;
      ad.mesh = std::move(ar.mesh);
      assemblies.push_back(std::move(ad));
      continue;
    }
    for (const SurfaceComponent& c : model.components) {
      Processed p{c.name, process_component(c, model.source, job.options, static_cast<int>(done.size()) + 1, job.output.timings)};
      if (model.stats.faces_flipped_for_consistency || model.stats.components_flipped_outward) {
        p.outcome.json["orientation_fixed"] = {{"faces_flipped", model.stats.faces_flipped_for_consistency},
                                               {"components_flipped_outward", model.stats.components_flipped_outward}};
      }
      result.failed += p.outcome.failed ? 1 : 0;
      result.quads += p.outcome.surface.num_faces();
      add_hex_figures(p.outcome);
      done.push_back(std::move(p));
    }
  }
  result.stages_seconds = seconds_since(t_stages);

  const auto t_write = Clock::now();
  const OutputSpec& out = job.output;
  const std::filesystem::path dir(out.directory);
  const bool per_component = !out.surface_formats.empty() || !out.hex_formats.empty() || out.pictures || out.report;
  if (per_component) {
    std::filesystem::create_directories(dir);
    remove_stale_temporaries(dir);
  }
  for (Processed& p : done) {
    nlohmann::json files = nlohmann::json::array();
    auto wrote = [&](const std::string& path) {
      result.written.push_back(path);
      files.push_back(path);
    };
    // What an earlier run wrote for this component and this one does not (a hex mesh of a
    // component that now fails, a format no longer asked for) would sit beside the new report.
    if (per_component) remove_old_outputs(dir, p.name, out, p.outcome.hex.has_value(), p.outcome.surface.num_faces() > 0);
    for (const std::string& fmt : out.surface_formats) {
      const std::string path = (dir / (p.name + ".surface." + fmt)).string();
      write_surface(path, p.outcome.surface.to_poly());
      wrote(path);
    }
    if (p.outcome.hex) {
      for (const std::string& fmt : out.hex_formats) {
        const std::string path = (dir / (p.name + ".hex." + fmt)).string();
        write_hex_mesh(path, p.outcome.hex->mesh);
        wrote(path);
      }
    }
    if (out.pictures && p.outcome.surface.num_faces() > 0) {
      const std::string png = p.name + ".surface.png";
      PictureOptions po;
      po.chords = p.outcome.surface.is_quad_mesh();
      po.render.width = 800;
      po.render.height = 600;
      write_surface_picture((dir / png).string(), p.outcome.surface, po);
      result.written.push_back((dir / png).string());
      p.outcome.json["pictures"] =
          nlohmann::json::array({{{"file", png}, {"caption", "final surface with its chords (self-intersecting ones in red)"}}});
    }
    if (per_component) p.outcome.json["outputs"] = files;
  }
  // An assembly's glued mesh and its surface (every quad once) beside its regions' files.
  for (AssemblyDone& ad : assemblies) {
    nlohmann::json files = nlohmann::json::array();
    if (per_component) remove_old_outputs(dir, ad.name, out, ad.mesh.has_value(), true);
    for (const std::string& fmt : out.surface_formats) {
      const std::string path = (dir / (ad.name + ".surface." + fmt)).string();
      write_surface(path, ad.surface);
      result.written.push_back(path);
      files.push_back(path);
    }
    if (ad.mesh) {
      for (const std::string& fmt : out.hex_formats) {
        const std::string path = (dir / (ad.name + ".hex." + fmt)).string();
        write_hex_mesh(path, *ad.mesh, &ad.boundary);
        result.written.push_back(path);
        files.push_back(path);
      }
    }
    if (per_component) ad.json["outputs"] = files;
  }
  // Every component in one file: the hexes with their points renumbered, the surfaces with one
  // face group per component; an assembly once, glued, with its own groups.
  hex::HexMesh all;
  PolyMesh surfaces;
  HexBoundary all_boundary;
  for (const AssemblyDone& ad : assemblies) {
    const auto offset = static_cast<std::uint32_t>(all.points.size());
    if (ad.mesh) {
      all.points.insert(all.points.end(), ad.mesh->points.begin(), ad.mesh->points.end());
      for (auto hx : ad.mesh->hexes) {
        for (std::uint32_t& v : hx) v += offset;
        all.hexes.push_back(hx);
      }
      all.hex_group.insert(all.hex_group.end(), ad.mesh->hex_group.begin(), ad.mesh->hex_group.end());
      all.group_names.insert(all.group_names.end(), ad.mesh->group_names.begin(), ad.mesh->group_names.end());
      for (std::size_t q = 0; q < ad.boundary.quads.size(); ++q) {
        auto quad = ad.boundary.quads[q];
        for (std::uint32_t& v : quad) v += offset;
        all_boundary.quads.push_back(quad);
        all_boundary.quad_group.push_back(ad.boundary.quad_group[q]);
      }
      all_boundary.group_names.insert(all_boundary.group_names.end(), ad.boundary.group_names.begin(),
                                      ad.boundary.group_names.end());
    }
    if (!out.surface_file.empty()) surfaces.append(ad.surface);
    surfaces.group_names.insert(surfaces.group_names.end(), ad.surface.group_names.begin(), ad.surface.group_names.end());
  }
  for (std::size_t k = 0; k < done.size(); ++k) {
    const ComponentOutcome& o = done[k].outcome;
    if (done[k].assembly >= 0) continue;
    if (o.hex) {
      const auto offset = static_cast<std::uint32_t>(all.points.size());
      all.points.insert(all.points.end(), o.hex->mesh.points.begin(), o.hex->mesh.points.end());
      for (auto hx : o.hex->mesh.hexes) {
        for (std::uint32_t& v : hx) v += offset;
        all.hexes.push_back(hx);
      }
      all.hex_group.insert(all.hex_group.end(), o.hex->mesh.hex_group.begin(), o.hex->mesh.hex_group.end());
    }
    if (!out.surface_file.empty()) surfaces.append(o.surface.to_poly(), static_cast<int>(k) + 1);
  }
  if (result.failed == 0) {
    if (!all.hexes.empty()) result.quality = hex::mesh_quality(all);
    if (!out.hex_file.empty()) {
      write_hex_mesh(out.hex_file, all, all_boundary.quads.empty() ? nullptr : &all_boundary);
      result.written.push_back(out.hex_file);
    }
    if (!out.surface_file.empty()) {
      write_surface(out.surface_file, surfaces);
      result.written.push_back(out.surface_file);
    }
  }
  result.write_seconds = seconds_since(t_write);

  nlohmann::json report;
  report["job"] = job.name;
  report["hexcycle_version"] = kVersion;
  report["density"] = pipeline::to_string(job.options.density.type);
  nlohmann::json comps = nlohmann::json::array();
  for (Processed& p : done) comps.push_back(std::move(p.outcome.json));
  report["components"] = std::move(comps);
  if (!assemblies.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (AssemblyDone& ad : assemblies) list.push_back(std::move(ad.json));
    report["assemblies"] = std::move(list);
  }
  report["failed"] = result.failed;
  if (out.timings) {
    report["seconds"] = {{"load", result.load_seconds}, {"stages", result.stages_seconds}, {"write", result.write_seconds}};
  }
  spdlog::info("seconds: load {:.3f}, stages {:.3f}, write {:.3f}", result.load_seconds, result.stages_seconds,
               result.write_seconds);
  if (out.report) {
    const std::string path = (dir / "report.json").string();
    AtomicFile f(path);
    f.stream() << report.dump(2) << '\n';
    f.commit();
    result.written.push_back(path);
    if (out.pictures) {
      const std::string html = (dir / "report.html").string();
      write_report_html(html, report);
      result.written.push_back(html);
    }
  }
  result.components = done.size();
  result.report = std::move(report);
  return result;
}

nlohmann::json mesh_summary(const RunResult& r, const std::string& file) {
  nlohmann::json j;
  j["file"] = file;
  j["quads"] = r.quads;
  j["hexes"] = r.hexes;
  j["failed"] = r.failed;
  if (r.quality) j["quality"] = quality_json(*r.quality);  // no hexes (hex stage off): no quality to report
  j["components"] = r.report["components"];
  const double hex_s = r.search_seconds + r.build_seconds + r.check_seconds + r.smooth_seconds;
  j["seconds"] = {{"load", r.load_seconds},     {"surface", std::max(0.0, r.stages_seconds - hex_s)},
                  {"search", r.search_seconds}, {"build", r.build_seconds},
                  {"check", r.check_seconds},   {"smooth", r.smooth_seconds},
                  {"write", r.write_seconds}};
  return j;
}

}  // namespace hexcycle::io
