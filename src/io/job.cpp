#include "io/job.h"

#include <algorithm>
#include <array>
#include <climits>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "io/input_file.h"
#include "io/json_text.h"

namespace hexcycle::io {

const std::vector<JobObject>& job_objects() {
  static const std::vector<JobObject> objects = {
      {"", {"name", "components", "density", "stages", "output", "limits"}},
      {"/components/*", {"name", "file", "shape", "groups"}},
      {"/components/*/shape", {"type", "cells", "size"}},
      {"/density", {"type", "size", "scale", "groups", "attractors"}},
      {"/density/attractors/*", {"type", "center", "radius", "min", "max", "size", "growth"}},
      {"/stages", {"load", "surface", "hex"}},
      {"/stages/load", {"fix_orientation"}},
      {"/stages/surface",
       {"modify", "sparsify", "plane_angle", "sparsify_min_angle", "sparsify_tolerance", "sparsify_tolerance_alt",
        "sparsify_min_angle_alt", "sparsify_max_edge", "remesh", "remesh_alt", "remesh_sharp_angle", "sharp_angle",
        "smooth_sweeps", "cancel", "coarse", "merge", "uniform", "coarsen"}},
      {"/stages/hex",
       {"enabled", "sharp_angle", "max_backtracks", "max_depth", "sweeps", "search_checks", "lookahead_checks", "smooth",
        "untangle_rounds", "pillow", "pillow_retry_sj", "valence_weight", "valence_retry", "valence_retry_sj", "split",
        "split_balance"}},
      {"/output", {"directory", "surface", "report", "timings", "pictures", "hex"}},
      {"/limits", {"max_quads", "max_hexes"}},
  };
  return objects;
}

namespace {

using nlohmann::json;

// A bound as a user writes it: 0.25, 10.
std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// A JSON value with its path, for checked access.
struct Node {
  const json& value;
  std::string path;

  [[noreturn]] void fail(const std::string& what) const { throw JobError(path.empty() ? "/" : path, what); }
  Node at(const std::string& key) const { return {value.at(key), path + "/" + key}; }
  Node at(std::size_t i) const { return {value.at(i), path + "/" + std::to_string(i)}; }
  bool has(const std::string& key) const { return value.contains(key); }

  // `pattern` names the object in job_objects(), whose keys are the ones allowed here.
  void expect_object(const char* pattern) const {
    const std::vector<const char*>* keys = nullptr;
    for (const JobObject& o : job_objects()) {
      if (std::string_view(o.path) == pattern) keys = &o.keys;
    }
    if (!keys) throw std::logic_error(std::string("job parser: no key table for ") + pattern);
    const std::vector<const char*>& allowed = *keys;
    if (!value.is_object()) fail("expected an object, found " + std::string(value.type_name()));
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (!ok.count(it.key())) {
        std::string known;
        for (const char* k : allowed) known += (known.empty() ? "" : ", ") + std::string(k);
        throw JobError(path + "/" + it.key(), "unknown key (known here: " + known + ")");
      }
    }
  }
  std::string str() const {
    if (!value.is_string()) fail("expected a string, found " + std::string(value.type_name()));
    return value.get<std::string>();
  }
  bool boolean() const {
    if (!value.is_boolean()) fail("expected true or false, found " + std::string(value.type_name()));
    return value.get<bool>();
  }
  double number() const {
    if (!value.is_number()) fail("expected a number, found " + std::string(value.type_name()));
    return value.get<double>();
  }
  int integer() const {
    if (!value.is_number_integer()) fail("expected an integer, found " + std::string(value.type_name()));
    // nlohmann keeps integers as 64-bit; get<int> would wrap one outside int's range.
    if (value.is_number_unsigned() ? value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT_MAX)
                                   : value.get<std::int64_t>() < INT_MIN || value.get<std::int64_t>() > INT_MAX) {
      fail("the integer " + quoted(value) + " is out of range (at most " + std::to_string(INT_MAX) + ")");
    }
    return value.get<int>();
  }
  std::size_t size() const {
    if (!value.is_array()) fail("expected an array, found " + std::string(value.type_name()));
    return value.size();
  }
};

ShapeParams parse_shape(const Node& n) {
  n.expect_object("/components/*/shape");
  if (!n.has("type")) n.fail("missing key 'type' (box, sphere, cylinder, torus or plate)");
  ShapeParams p;
  p.name = n.at("type").str();
  const bool torus = p.name == "torus", plate = p.name == "plate";
  if (p.name != "box" && p.name != "sphere" && p.name != "cylinder" && !torus && !plate) {
    n.at("type").fail("unknown shape '" + p.name + "' (known: box, sphere, cylinder, torus, plate)");
  }
  std::vector<int> cells;
  std::vector<double> size;
  if (n.has("cells")) {
    const Node c = n.at("cells");
    for (std::size_t i = 0; i < c.size(); ++i) {
      cells.push_back(c.at(i).integer());
      if (cells.back() < 1) c.at(i).fail("cell counts must be at least 1");
    }
  }
  if (n.has("size")) {
    const Node s = n.at("size");
    for (std::size_t i = 0; i < s.size(); ++i) {
      size.push_back(s.at(i).number());
      if (!(size.back() > 0 && size.back() <= kMaxCoordinate)) s.at(i).fail("sizes must be positive and at most 1e100");
    }
  }
  const std::size_t want_cells = p.name == "sphere" ? 1 : (torus || plate ? 2 : 3);
  const std::size_t want_size = p.name == "box" ? 3 : (p.name == "sphere" ? 1 : (plate ? 0 : 2));
  if (!cells.empty() && cells.size() != want_cells) {
    n.at("cells").fail(p.name + " takes " + std::to_string(want_cells) + " cell counts");
  }
  if (!size.empty() && size.size() != want_size) n.at("size").fail(p.name + " takes " + std::to_string(want_size) + " sizes");
  if (torus || plate) {
    // As `hexcycle shape`: torus N M around the axis and the tube, radii R r; plate HOLES SPLITS.
    p = shape_defaults(p.name);
    if (!cells.empty()) {
      p.nx = cells[0];
      p.ny = cells[1];
    }
    if (!size.empty()) {
      p.sx = size[0];
      p.sy = size[1];
      if (!(p.sy < p.sx)) n.at("size").fail("the tube radius must be smaller than the torus radius");
    }
    if (torus && (p.nx < 3 || p.ny < 3)) n.at("cells").fail("a torus takes at least 3 quads each way");
  } else if (p.name == "box") {
    if (!cells.empty()) {
      p.nx = cells[0];
      p.ny = cells[1];
      p.nz = cells[2];
    }
    if (!size.empty()) {
      p.sx = size[0];
      p.sy = size[1];
      p.sz = size[2];
    }
  } else if (p.name == "sphere") {
    p.nx = cells.empty() ? 4 : cells[0];
    if (!size.empty()) p.sx = size[0];
  } else {
    p.nx = 2;
    p.ny = 1;
    p.nz = 2;
    if (!cells.empty()) {
      p.nx = cells[0];
      p.ny = cells[1];
      p.nz = cells[2];
    }
    p.sx = 1;
    p.sz = 2;
    if (!size.empty()) {
      p.sx = size[0];
      p.sz = size[1];
    }
  }
  return p;
}

std::vector<std::string> parse_formats(const Node& n, std::initializer_list<const char*> known) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = n.at(i).str();
    bool ok = false;
    std::string list;
    for (const char* k : known) {
      ok = ok || f == k;
      list += (list.empty() ? "" : ", ") + std::string(k);
    }
    if (!ok) n.at(i).fail("unknown format '" + f + "' (known: " + list + ")");
    out.push_back(f);
  }
  return out;
}

// A string among `names` (an enum's values in order), as that enum.
template <class E, std::size_t N>
E choice(const Node& n, const std::array<const char*, N>& names) {
  const std::string v = n.str();
  std::string list;
  for (std::size_t k = 0; k < N; ++k) {
    if (v == names[k]) return static_cast<E>(k);
    list += std::string(k == 0 ? "" : k + 1 == N ? " or " : ", ") + "\"" + names[k] + "\"";
  }
  n.fail("must be " + list);
}

// The "stages" object (job files and `hexcycle mesh --set`).
void parse_stages(const Node& s, Job& job) {
  s.expect_object("/stages");
  if (s.has("surface")) {
    const Node su = s.at("surface");
    su.expect_object("/stages/surface");
    pipeline::SurfaceOptions& o = job.options.surface;
    if (su.has("modify")) o.modify = su.at("modify").boolean();
    if (su.has("merge")) o.merge = su.at("merge").boolean();
    if (su.has("uniform")) o.uniform = su.at("uniform").boolean();
    if (su.has("coarsen")) o.coarsen = su.at("coarsen").boolean();
    using pipeline::CancelMode, pipeline::CoarseMode, pipeline::SparsifyMode;
    if (su.has("cancel")) o.cancel = choice<CancelMode>(su.at("cancel"), std::array{"collapse", "collapse_split", "split"});
    if (su.has("coarse")) o.coarse = choice<CoarseMode>(su.at("coarse"), std::array{"auto", "split", "pair"});
    if (su.has("sparsify")) o.sparsify = choice<SparsifyMode>(su.at("sparsify"), std::array{"auto", "always", "never"});
    // A number in [lo, hi], `what` saying in what unit.
    const auto number_in = [&](const char* key, double* value, double lo, double hi, const std::string& what) {
      if (!su.has(key)) return;
      *value = su.at(key).number();
      if (!(*value >= lo && *value <= hi))
        su.at(key).fail("must be in [" + number_text(lo) + ", " + number_text(hi) + "] " + what);
    };
    number_in("plane_angle", &o.plane_angle, 0, 10, "degrees");
    number_in("sparsify_min_angle", &o.sparsify_min_angle, 0, 40, "degrees");
    number_in("sparsify_tolerance", &o.sparsify_tolerance, 0, 1, "(a fraction of the target size)");
    number_in("sparsify_tolerance_alt", &o.sparsify_tolerance_alt, 0, 1, "(a fraction of the target size)");
    number_in("sparsify_min_angle_alt", &o.sparsify_min_angle_alt, 0, 40, "degrees");
    number_in("remesh", &o.remesh, 0, 8, "(a multiple of the target size; 0: off)");
    if (su.has("remesh_alt")) {
      const Node r = su.at("remesh_alt");
      o.remesh_alt.clear();
      for (std::size_t i = 0; i < r.size(); ++i) {
        o.remesh_alt.push_back(r.at(i).number());
        if (!(o.remesh_alt.back() > 0 && o.remesh_alt.back() <= 8))
          r.at(i).fail("must be in (0, 8] (a multiple of the target size)");
      }
    }
    number_in("remesh_sharp_angle", &o.remesh_sharp_angle, 1, 90, "degrees");
    number_in("sparsify_max_edge", &o.sparsify_max_edge, 1, 10, "(a multiple of the target size)");
    number_in("sharp_angle", &o.sharp_angle, 1, 90, "degrees");
    if (su.has("smooth_sweeps")) {
      o.smooth_sweeps = su.at("smooth_sweeps").integer();
      if (!(o.smooth_sweeps >= 0 && o.smooth_sweeps <= 1000)) su.at("smooth_sweeps").fail("must be in [0, 1000]");
    }
  }
  if (s.has("load")) {
    const Node l = s.at("load");
    l.expect_object("/stages/load");
    if (l.has("fix_orientation")) job.load.fix_orientation = l.at("fix_orientation").boolean();
  }
  if (s.has("hex")) {
    const Node h = s.at("hex");
    h.expect_object("/stages/hex");
    pipeline::HexStageOptions& x = job.options.hex;
    hex::HexOptions& m = x.mesh;
    if (h.has("enabled")) x.enabled = h.at("enabled").boolean();
    if (h.has("sharp_angle")) {
      m.scheme.sharp_angle_deg = h.at("sharp_angle").number();
      if (!(m.scheme.sharp_angle_deg > 0 && m.scheme.sharp_angle_deg < 180))
        h.at("sharp_angle").fail("the sharp angle must be in (0, 180) degrees");
      m.split_options.sharp_angle_deg = m.scheme.sharp_angle_deg;  // §4.1's edge costs: the same sharp edges
    }
    // A count in [0, most]: each bounds work that grows with it (docs/jobs.md gives the bounds).
    auto count = [&](const char* key, int most) -> std::optional<int> {
      if (!h.has(key)) return std::nullopt;
      const int v = h.at(key).integer();
      if (v < 0 || v > most) h.at(key).fail("must be in [0, " + std::to_string(most) + "]");
      return v;
    };
    if (const auto v = count("max_backtracks", 1000000)) m.scheme.max_backtracks = *v;
    if (const auto v = count("max_depth", 10000)) m.scheme.max_depth = *v;
    if (const auto v = count("sweeps", 10000)) m.scheme.sweeps = *v;
    if (const auto v = count("search_checks", 1000000000)) {
      m.scheme.search.max_checks = static_cast<std::size_t>(*v);
      m.scheme.combinatorial = *v > 0;
    }
    if (const auto v = count("lookahead_checks", 1000000000)) {
      // 0 turns the lookahead retry off; any other budget keeps its default surface size.
      m.scheme.lookahead_max_checks = static_cast<std::size_t>(*v);
      m.scheme.lookahead_max_faces = *v == 0 ? 0 : hex::SchemeOptions{}.lookahead_max_faces;
    }
    if (const auto v = count("untangle_rounds", 10000)) m.embed.smoothing.max_untangle_rounds = *v;
    if (h.has("smooth")) m.embed.smooth = h.at("smooth").boolean();
    if (h.has("pillow")) m.pillow = choice<hex::PillowMode>(h.at("pillow"), std::array{"auto", "always", "never"});
    if (h.has("split")) m.split = choice<hex::SplitMode>(h.at("split"), std::array{"auto", "never"});
    if (h.has("split_balance"))
      m.split_options.balance = choice<hex::SplitBalance>(h.at("split_balance"), std::array{"grow", "exchange", "both"});
    const auto number_in = [&](const char* key, double* value, double hi) {
      if (!h.has(key)) return;
      *value = h.at(key).number();
      if (!(*value >= 0 && *value <= hi)) h.at(key).fail("must be in [0, " + number_text(hi) + "]");
    };
    number_in("valence_weight", &m.scheme.valence_weight, 100);
    number_in("pillow_retry_sj", &m.pillow_retry_sj, 1);
    number_in("valence_retry", &x.valence_retry, 100);
    number_in("valence_retry_sj", &x.valence_retry_sj, 1);
  }
}

}  // namespace

Job parse_job(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = parse_json(text);
  } catch (const FormatError& e) {
    throw JobError("/", e.what());
  }
  Job job;
  job.path = path;
  const Node root{doc, ""};
  root.expect_object("");
  if (root.has("name")) job.name = root.at("name").str();
  if (!root.has("components")) root.fail("missing key 'components' (the surfaces to mesh)");
  const Node comps = root.at("components");
  if (comps.size() == 0) comps.fail("at least one component is needed");
  const std::filesystem::path base = path.empty() ? std::filesystem::path() : std::filesystem::path(path).parent_path();
  std::set<std::string> names;
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const Node c = comps.at(i);
    c.expect_object("/components/*");
    ComponentSpec spec;
    spec.name = c.has("name") ? c.at("name").str() : "component" + std::to_string(i);
    // The name prefixes the component's files: nothing a file name cannot hold or that would cut it.
    const bool control =
        std::any_of(spec.name.begin(), spec.name.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; });
    if (spec.name.empty() || spec.name.find_first_of("/\\") != std::string::npos || control || spec.name == "." ||
        spec.name == "..") {
      c.at("name").fail("a component name must be non-empty and hold no path separator or control character (NUL, line break)");
    }
    if (!names.insert(spec.name).second) c.at("name").fail("duplicate component name '" + spec.name + "'");
    if (c.has("file") == c.has("shape")) c.fail("give exactly one of 'file' and 'shape'");
    if (c.has("file")) {
      const std::string f = c.at("file").str();
      const std::filesystem::path fp(f);
      spec.file = fp.is_absolute() || base.empty() ? f : (base / fp).lexically_normal().string();
    } else {
      spec.shape = parse_shape(c.at("shape"));
    }
    if (c.has("groups")) {
      const Node g = c.at("groups");
      for (std::size_t k = 0; k < g.size(); ++k) spec.groups.push_back(g.at(k).integer());
    }
    job.components.push_back(std::move(spec));
  }
  if (root.has("density")) {
    const Node d = root.at("density");
    d.expect_object("/density");
    pipeline::DensitySpec& density = job.options.density;
    std::string type = pipeline::to_string(density.type);
    if (d.has("type")) type = d.at("type").str();
    if (type == "uniform" || type == "input") {
      if (type == "uniform") {
        density.type = pipeline::DensityType::uniform;
        if (!d.has("size")) d.fail("a uniform density needs 'size' (target edge length)");
        if (d.has("scale")) d.at("scale").fail("'scale' belongs to the input density; a uniform one takes 'size'");
        density.size = d.at("size").number();
        if (!(density.size > 0)) d.at("size").fail("the target edge length must be positive");
      } else {
        density.type = pipeline::DensityType::input;
        if (d.has("size"))
          d.at("size").fail("the input density takes its sizes from the input's edges ('scale' multiplies them)");
        if (d.has("scale")) density.scale = d.at("scale").number();
        if (!(density.scale > 0)) d.at("scale").fail("the scale must be positive");
      }
      if (d.has("groups")) {
        const Node g = d.at("groups");
        if (!g.value.is_object()) g.fail("expected an object {\"GROUP\": size, ...}");
        for (auto it = g.value.begin(); it != g.value.end(); ++it) {
          const Node gi = g.at(it.key());
          long long tag = 0;
          try {
            std::size_t used = 0;
            tag = std::stoll(it.key(), &used);
            if (used != it.key().size()) throw std::invalid_argument("trailing");
          } catch (const std::exception&) {
            gi.fail("a face group key must be an integer tag");
          }
          const double sz = gi.number();
          if (!(sz > 0)) gi.fail("the target edge length must be positive");
          density.group_size[static_cast<int>(tag)] = sz;
        }
      }
      if (d.has("attractors")) {
        const Node list = d.at("attractors");
        for (std::size_t i = 0; i < list.size(); ++i) {
          const Node a = list.at(i);
          a.expect_object("/density/attractors/*");
          surface::Attractor spec;
          if (!a.has("type")) a.fail("missing key 'type' (point or box)");
          const std::string kind = a.at("type").str();
          auto vec = [&](const char* key) {
            const Node v = a.at(key);
            if (v.size() != 3) v.fail("expected [x, y, z]");
            return Vec3{v.at(std::size_t{0}).number(), v.at(std::size_t{1}).number(), v.at(std::size_t{2}).number()};
          };
          if (kind == "point") {
            spec.kind = surface::Attractor::Kind::point;
            if (!a.has("center")) a.fail("a point attractor needs 'center'");
            if (a.has("min") || a.has("max")) a.fail("a point attractor takes 'center' and 'radius', not 'min'/'max'");
            spec.a = vec("center");
            if (a.has("radius")) spec.radius = a.at("radius").number();
            if (spec.radius < 0) a.at("radius").fail("the radius must not be negative");
          } else if (kind == "box") {
            spec.kind = surface::Attractor::Kind::box;
            if (!a.has("min") || !a.has("max")) a.fail("a box attractor needs 'min' and 'max'");
            if (a.has("center") || a.has("radius")) a.fail("a box attractor takes 'min' and 'max', not 'center'/'radius'");
            spec.a = vec("min");
            spec.b = vec("max");
            if (!(spec.a.x <= spec.b.x && spec.a.y <= spec.b.y && spec.a.z <= spec.b.z))
              a.at("max").fail("max must not be below min");
          } else {
            a.at("type").fail("unknown attractor type '" + kind + "' (known: point, box)");
          }
          if (!a.has("size")) a.fail("an attractor needs 'size' (the target edge length at it)");
          spec.size = a.at("size").number();
          if (!(spec.size > 0)) a.at("size").fail("the target edge length must be positive");
          if (a.has("growth")) spec.growth = a.at("growth").number();
          if (!(spec.growth >= 1)) a.at("growth").fail("the growth rate must be at least 1");
          density.attractors.push_back(spec);
        }
      }
    } else if (type == "keep") {
      density.type = pipeline::DensityType::keep;
      if (d.has("size") || d.has("scale") || d.has("groups") || d.has("attractors"))
        d.fail("'keep' takes no size, scale, groups or attractors");
    } else {
      d.at("type").fail("unknown density type '" + type + "' (known: keep, uniform, input)");
    }
  }
  if (root.has("stages")) parse_stages(root.at("stages"), job);
  if (root.has("limits")) {
    const Node l = root.at("limits");
    l.expect_object("/limits");
    for (const auto& [key, value] :
         {std::pair{"max_quads", &job.options.limits.max_quads}, std::pair{"max_hexes", &job.options.limits.max_hexes}}) {
      if (!l.has(key)) continue;
      *value = l.at(key).number();
      if (!(*value >= 1 && *value <= 1e15)) l.at(key).fail("must be in [1, 1e15]");
    }
  }
  // A built-in shape is made before the stages: its quads against the limit now, before it is made.
  for (std::size_t i = 0; i < job.components.size(); ++i) {
    const ComponentSpec& c = job.components[i];
    if (c.shape && !(shape_quads(*c.shape) <= job.options.limits.max_quads)) {
      throw JobError("/components/" + std::to_string(i) + "/shape/cells",
                     "the shape has " + number_text(shape_quads(*c.shape)) + " quads: more than the limit of " +
                         number_text(job.options.limits.max_quads) + " (job key limits.max_quads)");
    }
  }
  if (root.has("output")) {
    const Node o = root.at("output");
    o.expect_object("/output");
    if (o.has("directory")) job.output.directory = o.at("directory").str();
    if (job.output.directory.empty()) o.at("directory").fail("the output directory must not be empty");
    if (o.has("surface")) job.output.surface_formats = parse_formats(o.at("surface"), {"obj", "vtk"});
    if (o.has("hex")) job.output.hex_formats = parse_formats(o.at("hex"), {"vtk", "vtu", "msh", "mesh"});
    if (o.has("report")) job.output.report = o.at("report").boolean();
    if (o.has("timings")) job.output.timings = o.at("timings").boolean();
    if (o.has("pictures")) job.output.pictures = o.at("pictures").boolean();
  }
  return job;
}

void apply_settings(Job& job, const std::vector<std::string>& settings) {
  if (settings.empty()) return;
  json doc = job_to_json(job);
  for (const std::string& setting : settings) {
    const std::size_t eq = setting.find('=');
    std::string key = setting.substr(0, eq);
    if (eq == std::string::npos || key.empty() || key.front() == '.' || key.back() == '.') {
      throw JobError("--set " + setting, "expected KEY=VALUE, for example density.size=0.2 or hex.pillow=always");
    }
    // A stage's key may leave out "stages.": surface.*, hex.*, load.*.
    const std::string first = key.substr(0, key.find('.'));
    if (!doc.contains(first)) key = "stages." + key;
    const std::string text = setting.substr(eq + 1);
    json value;  // a number, true/false, an array or a quoted string; else the text itself
    try {
      value = parse_json(text);
    } catch (const FormatError&) {
      value = text;
    }
    json* at = &doc;
    for (std::size_t from = 0;;) {
      const std::size_t dot = key.find('.', from);
      const std::string part = key.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
      if (part.empty()) throw JobError("--set " + setting, "empty key between dots");
      if (at->is_array()) {
        std::size_t i = 0, used = 0;
        try {
          i = std::stoul(part, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != part.size() || i >= at->size()) {
          throw JobError("--set " + setting, "'" + part + "' is no index of the array (0.." + std::to_string(at->size()) + ")");
        }
        at = &(*at)[i];
      } else {
        if (at->is_null()) *at = json::object();
        if (!at->is_object()) throw JobError("--set " + setting, "'" + part + "' is set inside a value");
        at = &(*at)[part];
      }
      if (dot == std::string::npos) break;
      from = dot + 1;
    }
    *at = std::move(value);
  }
  // Checked as a job file is; file paths are already resolved, so none is resolved again. Unless a
  // setting names them, the components stay the job's own (`mesh` names one after its path,
  // which a job file may not), checked under stand-in names.
  bool components_set = false;
  for (const std::string& setting : settings) components_set = components_set || setting.rfind("components", 0) == 0;
  if (!components_set) {
    json stand_in = json::array();
    for (std::size_t i = 0; i < doc["components"].size() || stand_in.empty(); ++i) {
      json c = {{"name", "c" + std::to_string(i)}, {"file", "-"}};
      if (i < job.components.size() && job.components[i].shape)
        c = {{"name", c["name"]}, {"shape", doc["components"][i]["shape"]}};
      stand_in.push_back(c);
    }
    doc["components"] = stand_in;
  }
  Job updated;
  try {
    updated = parse_job(doc.dump(), "");
  } catch (const JobError& e) {
    const std::string& at = e.path();
    throw JobError("--set " + (at.size() > 1 && at[0] == '/' ? at.substr(1) : at), std::string(e.what()).substr(at.size() + 2));
  }
  if (!components_set) updated.components = job.components;
  updated.path = job.path;
  updated.output.hex_file = job.output.hex_file;
  updated.output.surface_file = job.output.surface_file;
  job = std::move(updated);
}

Job load_job(const std::string& path) {
  check_input_file(path, "job file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open job file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return parse_job(ss.str(), path);
  } catch (const JobError& e) {
    throw JobError(path + ":" + e.path(), std::string(e.what()).substr(e.path().size() + 2));
  }
}

}  // namespace hexcycle::io
