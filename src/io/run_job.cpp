#include "io/run_job.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include <spdlog/fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/handles.h"
#include "core/version.h"
#include "hex/quality.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/hex_pictures.h"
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
// NAME.surface.png, NAME.hex-cut.png, NAME.hex-worst.png) that this run will not write. O(formats).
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
  if (!out.pictures || !meshed) {
    std::filesystem::remove(dir / (name + ".hex-cut.png"), ec);
    std::filesystem::remove(dir / (name + ".hex-worst.png"), ec);
  }
}

// The pictures of a hex mesh for the report: the cut view coloured by scaled Jacobian and the
// ten worst hexes in place, appended to `pictures` (file names relative to `dir`).
void write_hex_pictures(const std::filesystem::path& dir, const std::string& name, const hex::HexMesh& mesh,
                        nlohmann::json& pictures, std::vector<std::string>& written) {
  const std::vector<double> sj = scaled_jacobians(mesh);
  RenderOptions ro;
  ro.width = 800;
  ro.height = 600;
  ro.edges = mesh.hexes.size() <= 200000;  // beyond, the edges hide the colours
  const std::string cut = name + ".hex-cut.png", worst = name + ".hex-worst.png";
  write_png((dir / cut).string(), hex_cut_image(mesh, sj, ro));
  written.push_back((dir / cut).string());
  write_png((dir / worst).string(), worst_hexes_image(mesh, sj, worst_hexes(sj, 10), ro));
  written.push_back((dir / worst).string());
  if (!pictures.is_array()) pictures = nlohmann::json::array();
  pictures.push_back({{"file", cut}, {"caption", "hexes behind a cut through the centre, coloured by scaled Jacobian"}});
  pictures.push_back({{"file", worst}, {"caption", "the ten worst hexes (smallest scaled Jacobian) in place"}});
}

// The final surface of a component with its face groups named: the input's names; faces of
// no group (tag 0) after the component; other unnamed tags "groupT". O(n).
PolyMesh named_surface(const ComponentOutcome& o, const std::string& component) {
  PolyMesh p = o.surface.to_poly();
  std::vector<int> tags(p.face_group.begin(), p.face_group.end());
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  for (int tag : tags) {
    std::string name = tag == 0 ? component : "group" + std::to_string(tag);
    for (const auto& [t, n] : o.group_names) {
      if (t == tag) name = n;
    }
    p.group_names.emplace_back(tag, name);
  }
  return p;
}

// The boundary quads of a hex mesh whose first points are `surface`'s, in its face groups.
HexBoundary boundary_of(const PolyMesh& surface) {
  HexBoundary b;
  for (std::size_t f = 0; f < surface.num_faces(); ++f) {
    const auto q = surface.face(f);
    b.quads.push_back({q[0], q[1], q[2], q[3]});
    b.quad_group.push_back(surface.face_group[f]);
  }
  b.group_names = surface.group_names;
  return b;
}

// The name of tag `tag` in `names`, or "groupT".
std::string group_label(const std::vector<std::pair<int, std::string>>& names, int tag) {
  for (const auto& [t, n] : names) {
    if (t == tag) return n;
  }
  return "group" + std::to_string(tag);
}

// Tags by name for a file that gathers the groups of several meshes: one tag per distinct name,
// the group's own tag when no other name has it (so an input's physical tags stay), else the
// next after the largest in use; in order of first use.
struct GroupTable {
  std::map<std::string, int> tag;
  std::set<int> used;
  std::vector<std::pair<int, std::string>> names;
  int of(const std::string& name, int own) {
    if (const auto it = tag.find(name); it != tag.end()) return it->second;
    const int t = own > 0 && !used.count(own) ? own : (used.empty() ? 1 : *used.rbegin() + 1);
    tag.emplace(name, t);
    used.insert(t);
    names.emplace_back(t, name);
    return t;
  }
};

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
  BoundingBox box;
  for (std::size_t m = 0; m < models.size(); ++m) {
    if (models[m].assembly) continue;
    for (std::size_t c = 0; c < models[m].components.size(); ++c) {
      where.emplace_back(m, c);
      polys.push_back(models[m].components[c].mesh.to_poly());
      for (const Vec3& p : polys.back().points) box.add(p);
    }
  }
  if (polys.size() < 2) return 0;
  const double tol = 1e-7 * norm(box.hi - box.lo);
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
  out.group_names = c.group_names;
  return out;
}

namespace {

// A component inside another (a cavity: a hollow solid given as its outer and inner surface)
// would be meshed as two solids filling both; such solids are refused, naming both. Components
// whose boxes nest are tested by the winding number of the inner one's first vertex.
void refuse_cavities(const std::vector<LoadedModel>& models) {
  struct Entry {
    const SurfaceComponent* c;
    const std::string* source;
    BoundingBox box;
  };
  std::vector<Entry> all;
  for (const LoadedModel& model : models) {
    if (model.assembly) continue;
    for (const SurfaceComponent& c : model.components) {
      if (c.mesh.num_vertices() == 0) continue;
      Entry e{&c, &model.source, {}};
      for (VertexId v : c.mesh.vertices()) e.box.add(c.mesh.position(v));
      all.push_back(e);
    }
  }
  for (const Entry& in : all)
    for (const Entry& out : all) {
      if (in.c == out.c || !out.box.contains(in.box)) continue;
      if (winding_number(out.c->mesh, in.c->mesh.position(VertexId(0))) == 0) continue;
      throw InputError(*in.source, 0,
                       "component '" + in.c->name + "' lies inside component '" + out.c->name +
                           "': a solid with a cavity is not meshed (each closed surface is meshed as a solid of its own)");
    }
}

}  // namespace

RunResult run_job(const Job& job) {
  RunResult result;
  std::size_t unmeshed = 0;  // regions of assemblies whose steps failed before any region was meshed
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
  refuse_cavities(models);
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
      ad.boundary = boundary_of(ad.surface);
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
          {"refine",
           {{"rung", st.refine_rung},
            {"fallback", st.refine_fallback},
            {"chord_classes", st.chord_classes},
            {"min_count", st.min_count},
            {"max_count", st.max_count},
            {"fit_bmatching", st.fit_bmatching},
            {"fit_chord_classes", st.fit_chord_classes},
            {"bmatching",
             {{"quads", st.bmatching.quads},
              {"min_points", st.bmatching.min_points},
              {"max_points", st.bmatching.max_points},
              {"odd_classes", st.bmatching.odd_classes},
              {"branching_edges", st.bmatching.branching_edges},
              {"branching_flipped", st.bmatching.branching_flipped},
              {"patches", st.bmatching.patches},
              {"matching_cost", st.bmatching.matching_cost},
              {"caps", st.bmatching.caps},
              {"relaxed_faces", st.bmatching.relaxed_faces}}}}},
          {"quads", st.quads},
          {"interface_quads", st.interface_quads},
          {"branching_edges", st.branching_edges},
          {"failed", ar.failed}};
      if (st.regions_with_handles > 0) {
        ad.json["handles"] = {{"regions", st.regions_with_handles},
                              {"doubled_classes", st.handle_parity_doubled},
                              {"all_doubled", st.handle_parity_all_doubled}};
      }
      if (st.polygons_split) {
        ad.json["polygon_split"] = {{"way", st.polygon_split},
                                    {"parity_unused", st.parity_unused},
                                    {"patches", st.parity_patches},
                                    {"branching_unknowns", st.parity_branching_unknowns},
                                    {"edges_split", st.parity.edges_split},
                                    {"quads_kept", st.parity.quads_kept},
                                    {"quads_in_two", st.parity.quads_in_two},
                                    {"quads_in_three", st.parity.quads_in_three},
                                    {"quads_in_three_as_four", st.parity.quads_in_three_as_four},
                                    {"quads_in_four", st.parity.quads_in_four},
                                    {"polygons", st.parity.polygons}};
      }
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
        if (ar.regions.empty()) {
          result.failed += model.components.size();
          unmeshed += model.components.size();
        }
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
    const PolyMesh surface = named_surface(p.outcome, p.name);
    for (const std::string& fmt : out.surface_formats) {
      const std::string path = (dir / (p.name + ".surface." + fmt)).string();
      write_surface(path, surface);
      wrote(path);
    }
    if (p.outcome.hex) {
      // The hexes as a volume named after the component, the boundary quads in the input's groups.
      hex::HexMesh& mesh = p.outcome.hex->mesh;
      if (mesh.group_names.empty()) {
        for (int tag : std::set<int>(mesh.hex_group.begin(), mesh.hex_group.end())) mesh.group_names.emplace_back(tag, p.name);
      }
      const HexBoundary boundary = boundary_of(surface);
      for (const std::string& fmt : out.hex_formats) {
        const std::string path = (dir / (p.name + ".hex." + fmt)).string();
        write_hex_mesh(path, mesh, &boundary);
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
    if (out.pictures && p.outcome.hex) {
      write_hex_pictures(dir, p.name, p.outcome.hex->mesh, p.outcome.json["pictures"], result.written);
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
      if (out.pictures) write_hex_pictures(dir, ad.name, *ad.mesh, ad.json["pictures"], result.written);
    }
    if (per_component) ad.json["outputs"] = files;
  }
  // Every component in one file: the hexes with their points renumbered, a volume per component
  // (an assembly: per region), the boundary quads and surface faces in their groups. Groups are
  // matched by name across the meshes: a component's own names when the job has one component,
  // "COMPONENT/GROUP" otherwise; an assembly's groups (its regions, "A|B") as they are.
  hex::HexMesh all;
  PolyMesh surfaces;
  HexBoundary all_boundary;
  GroupTable volume_tags, face_tags;
  const auto add_hexes = [&](const hex::HexMesh& m, const std::function<std::string(int)>& volume_name) {
    const auto offset = static_cast<std::uint32_t>(all.points.size());
    all.points.insert(all.points.end(), m.points.begin(), m.points.end());
    for (std::size_t h = 0; h < m.hexes.size(); ++h) {
      auto hx = m.hexes[h];
      for (std::uint32_t& v : hx) v += offset;
      all.hexes.push_back(hx);
      const int own = h < m.hex_group.size() ? m.hex_group[h] : 0;
      all.hex_group.push_back(volume_tags.of(volume_name(own), own));
    }
    return offset;
  };
  const auto add_faces = [&](const PolyMesh& s, std::uint32_t offset, const std::function<std::string(int)>& face_name,
                             bool hex_boundary) {
    if (!out.surface_file.empty()) {
      const std::size_t first = surfaces.num_faces();
      surfaces.append(s);
      for (std::size_t f = first; f < surfaces.num_faces(); ++f) {
        surfaces.face_group[f] = face_tags.of(face_name(surfaces.face_group[f]), surfaces.face_group[f]);
      }
    }
    if (!hex_boundary) return;
    for (std::size_t f = 0; f < s.num_faces(); ++f) {
      const auto q = s.face(f);
      all_boundary.quads.push_back({q[0] + offset, q[1] + offset, q[2] + offset, q[3] + offset});
      all_boundary.quad_group.push_back(face_tags.of(face_name(s.face_group[f]), s.face_group[f]));
    }
  };
  for (const AssemblyDone& ad : assemblies) {
    std::uint32_t offset = 0;
    if (ad.mesh) offset = add_hexes(*ad.mesh, [&](int tag) { return group_label(ad.mesh->group_names, tag); });
    add_faces(
        ad.surface, offset, [&](int tag) { return group_label(ad.surface.group_names, tag); }, ad.mesh.has_value());
  }
  std::size_t single = 0;
  for (const Processed& p : done) single += p.assembly < 0 ? 1 : 0;
  for (const Processed& p : done) {
    if (p.assembly >= 0) continue;
    const ComponentOutcome& o = p.outcome;
    const PolyMesh surface = named_surface(o, p.name);
    const auto face_name = [&](int tag) {
      const std::string n = group_label(surface.group_names, tag);
      return single == 1 && assemblies.empty() ? n : (n == p.name ? n : p.name + "/" + n);
    };
    std::uint32_t offset = 0;
    if (o.hex) offset = add_hexes(o.hex->mesh, [&](int) { return p.name; });
    add_faces(surface, offset, face_name, o.hex.has_value());
  }
  all.group_names = volume_tags.names;
  all_boundary.group_names = face_tags.names;
  surfaces.group_names = face_tags.names;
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
  report["options"] = job_to_json(job);  // the effective job: every key, defaults and --set included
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
  result.components = done.size() + unmeshed;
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
  if (r.report.contains("assemblies")) j["assemblies"] = r.report["assemblies"];  // a file of regions: as in report.json
  const double hex_s = r.search_seconds + r.build_seconds + r.check_seconds + r.smooth_seconds;
  j["seconds"] = {{"load", r.load_seconds},     {"surface", std::max(0.0, r.stages_seconds - hex_s)},
                  {"search", r.search_seconds}, {"build", r.build_seconds},
                  {"check", r.check_seconds},   {"smooth", r.smooth_seconds},
                  {"write", r.write_seconds}};
  return j;
}

}  // namespace hexcycle::io
