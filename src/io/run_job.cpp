#include "io/run_job.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>

#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/version.h"
#include "io/atomic_file.h"
#include "io/hex_io.h"
#include "io/pictures.h"
#include "io/report_html.h"
#include "io/report_json.h"
#include "io/surface_io.h"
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
};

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
    for (const SurfaceComponent& c : models[k].components) {
      const auto [it, fresh] = name_of.emplace(c.name, k);
      if (!fresh) {
        throw JobError((job.path.empty() ? "" : job.path + ":") + "/components/" + std::to_string(k) + "/name",
                       "the component name '" + c.name + "' is also the name of a component of /components/" +
                           std::to_string(it->second) + " (a file with several closed components gives NAME#0, NAME#1, …); " +
                           "names must be unique");
      }
    }
  }

  // What no stage can mesh, or the limits refuse, is refused before the first stage runs.
  {
    int group = 0;
    for (const LoadedModel& model : models) {
      for (const SurfaceComponent& c : model.components) {
        pipeline::check_component(c.mesh, {c.name, model.source, c.face_line, ++group}, job.options);
      }
    }
  }
  // Every stage on every component; bad input throws before anything is written.
  std::vector<Processed> done;
  const auto t_stages = Clock::now();
  for (const LoadedModel& model : models) {
    for (const SurfaceComponent& c : model.components) {
      Processed p{c.name, process_component(c, model.source, job.options, static_cast<int>(done.size()) + 1, job.output.timings)};
      if (model.stats.faces_flipped_for_consistency || model.stats.components_flipped_outward) {
        p.outcome.json["orientation_fixed"] = {{"faces_flipped", model.stats.faces_flipped_for_consistency},
                                               {"components_flipped_outward", model.stats.components_flipped_outward}};
      }
      result.failed += p.outcome.failed ? 1 : 0;
      result.quads += p.outcome.surface.num_faces();
      if (p.outcome.hex) {
        const hex::HexStats& st = p.outcome.hex->stats;
        result.hexes += p.outcome.hex->mesh.hexes.size();
        result.search_seconds += st.search_seconds;
        result.build_seconds += st.build_seconds;
        result.check_seconds += st.check_seconds;
        result.smooth_seconds += st.smooth_seconds;
      }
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
  // Every component in one file: the hexes with their points renumbered, the surfaces with one
  // face group per component.
  hex::HexMesh all;
  PolyMesh surfaces;
  for (std::size_t k = 0; k < done.size(); ++k) {
    const ComponentOutcome& o = done[k].outcome;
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
      write_hex_mesh(out.hex_file, all);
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
