#include "io/compare.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/errors.h"
#include "io/hex_io.h"
#include "io/surface_io.h"

namespace hexcycle::io {

namespace fs = std::filesystem;

namespace {

// Differences of one file, at most `max_per_file` listed and the rest counted.
class Sink {
 public:
  Sink(const CompareOptions& o, std::string file, std::vector<Difference>& out) : o_(o), file_(std::move(file)), out_(out) {}
  ~Sink() {
    if (extra_ > 0) out_.push_back({file_, "file", "and " + std::to_string(extra_) + " more differences"});
  }
  Sink(const Sink&) = delete;
  Sink& operator=(const Sink&) = delete;
  void add(std::string where, std::string what) {
    if (listed_ < o_.max_per_file) {
      out_.push_back({file_, std::move(where), std::move(what)});
      ++listed_;
    } else {
      ++extra_;
    }
  }

 private:
  const CompareOptions& o_;
  std::string file_;
  std::vector<Difference>& out_;
  std::size_t listed_ = 0, extra_ = 0;
};

bool close(double x, double y, const CompareOptions& o) {
  if (x == y) return true;
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  return std::abs(x - y) <= o.atol + o.rtol * std::max(std::abs(x), std::abs(y));
}

std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

std::string point_text(const Vec3& p) { return "(" + number(p.x) + ", " + number(p.y) + ", " + number(p.z) + ")"; }

bool ignored_key(const std::string& k) { return k == "seconds" || k == "measured" || k == "hexcycle_version"; }
bool path_key(const std::string& k) {
  return k == "source" || k == "input" || k == "file" || k == "outputs" || k == "directory" || k == "hex_file" ||
         k == "surface_file";
}

// A path's last component; other values unchanged (arrays element by element).
nlohmann::json last_components(const nlohmann::json& v) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    std::string out;
    // "a/x.obj + b/y.obj" (the sources of a job's assembly): each part.
    std::size_t start = 0;
    while (true) {
      const std::size_t plus = s.find(" + ", start);
      const std::string part = s.substr(start, plus == std::string::npos ? std::string::npos : plus - start);
      out += fs::path(part).filename().string();
      if (plus == std::string::npos) break;
      out += " + ";
      start = plus + 3;
    }
    return out;
  }
  if (v.is_array()) {
    nlohmann::json a = nlohmann::json::array();
    for (const nlohmann::json& x : v) a.push_back(last_components(x));
    return a;
  }
  return v;
}

void json_diff(const nlohmann::json& a, const nlohmann::json& b, const CompareOptions& o, const std::string& where, Sink& sink) {
  if (a.is_number() && b.is_number()) {
    if (a.is_number_float() || b.is_number_float()) {
      if (!close(a.get<double>(), b.get<double>(), o))
        sink.add(where, number(a.get<double>()) + " vs " + number(b.get<double>()));
    } else if (a != b) {
      sink.add(where, a.dump() + " vs " + b.dump());
    }
    return;
  }
  if (a.type() != b.type()) {
    sink.add(where, std::string(a.type_name()) + " " + a.dump() + " vs " + b.type_name() + " " + b.dump());
    return;
  }
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (ignored_key(it.key())) continue;
      const std::string at = where + "/" + it.key();
      if (!b.contains(it.key())) {
        sink.add(at, "only in A");
      } else if (path_key(it.key())) {
        json_diff(last_components(it.value()), last_components(b[it.key()]), o, at, sink);
      } else {
        json_diff(it.value(), b[it.key()], o, at, sink);
      }
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!ignored_key(it.key()) && !a.contains(it.key())) sink.add(where + "/" + it.key(), "only in B");
    }
    return;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) sink.add(where, std::to_string(a.size()) + " entries vs " + std::to_string(b.size()));
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
      json_diff(a[k], b[k], o, where + "/" + std::to_string(k), sink);
    return;
  }
  if (a != b) sink.add(where, a.dump() + " vs " + b.dump());
}

nlohmann::json read_json_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, "cannot open file for reading");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(p.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, "cannot open file for reading");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void compare_points(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const CompareOptions& o, Sink& sink) {
  if (a.size() != b.size()) sink.add("points", std::to_string(a.size()) + " vs " + std::to_string(b.size()));
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (!close(a[k].x, b[k].x, o) || !close(a[k].y, b[k].y, o) || !close(a[k].z, b[k].z, o))
      sink.add("point " + std::to_string(k), point_text(a[k]) + " vs " + point_text(b[k]));
  }
}

template <class T>
std::string list_text(const T& xs) {
  std::string s = "[";
  for (std::size_t k = 0; k < xs.size(); ++k) s += (k ? " " : "") + std::to_string(xs[k]);
  return s + "]";
}

template <class T>
void compare_groups(const std::vector<T>& a, const std::vector<T>& b, const char* what, Sink& sink) {
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    const T x = k < a.size() ? a[k] : T{}, y = k < b.size() ? b[k] : T{};
    if (x != y) sink.add(std::string(what) + " " + std::to_string(k), "group " + std::to_string(x) + " vs " + std::to_string(y));
  }
}

void compare_hex(const fs::path& pa, const fs::path& pb, const CompareOptions& o, Sink& sink) {
  HexBoundary ba, bb;
  const hex::HexMesh a = read_hex_mesh(pa.string(), &ba), b = read_hex_mesh(pb.string(), &bb);
  if (a.hexes.size() != b.hexes.size())
    sink.add("hexes", std::to_string(a.hexes.size()) + " vs " + std::to_string(b.hexes.size()));
  for (std::size_t k = 0; k < std::min(a.hexes.size(), b.hexes.size()); ++k) {
    if (a.hexes[k] != b.hexes[k]) sink.add("hex " + std::to_string(k), list_text(a.hexes[k]) + " vs " + list_text(b.hexes[k]));
  }
  compare_groups(a.hex_group, b.hex_group, "hex", sink);
  compare_points(a.points, b.points, o, sink);
  if (ba.quads.size() != bb.quads.size())
    sink.add("boundary quads", std::to_string(ba.quads.size()) + " vs " + std::to_string(bb.quads.size()));
  for (std::size_t k = 0; k < std::min(ba.quads.size(), bb.quads.size()); ++k) {
    if (ba.quads[k] != bb.quads[k])
      sink.add("boundary quad " + std::to_string(k), list_text(ba.quads[k]) + " vs " + list_text(bb.quads[k]));
  }
  compare_groups(ba.quad_group, bb.quad_group, "boundary quad", sink);
  if (a.group_names != b.group_names || ba.group_names != bb.group_names) sink.add("group names", "differ");
}

void compare_surface(const PolyMesh& a, const PolyMesh& b, const CompareOptions& o, Sink& sink) {
  if (a.num_faces() != b.num_faces()) sink.add("faces", std::to_string(a.num_faces()) + " vs " + std::to_string(b.num_faces()));
  for (std::size_t f = 0; f < std::min(a.num_faces(), b.num_faces()); ++f) {
    const auto fa = a.face(f), fb = b.face(f);
    if (!std::equal(fa.begin(), fa.end(), fb.begin(), fb.end()))
      sink.add("face " + std::to_string(f), list_text(std::vector<std::uint32_t>(fa.begin(), fa.end())) + " vs " +
                                                list_text(std::vector<std::uint32_t>(fb.begin(), fb.end())));
  }
  compare_groups(a.face_group, b.face_group, "face", sink);
  compare_points(a.points, b.points, o, sink);
  if (a.group_names != b.group_names) sink.add("group names", "differ");
}

enum class Kind { json_doc, hex, surface, vtk, skipped, bytes };

Kind kind_of(const fs::path& p) {
  const std::string ext = extension(p.string());
  if (ext == ".json") return Kind::json_doc;
  if (ext == ".vtu" || ext == ".mesh") return Kind::hex;
  if (ext == ".msh") return p.filename().string().find(".surface.") != std::string::npos ? Kind::surface : Kind::hex;
  if (ext == ".obj" || ext == ".off") return Kind::surface;
  if (ext == ".vtk") return Kind::vtk;
  if (ext == ".png" || ext == ".html") return Kind::skipped;
  return Kind::bytes;
}

void compare_files(const fs::path& a, const fs::path& b, const CompareOptions& o, const std::string& name,
                   std::vector<Difference>& out) {
  Sink sink(o, name, out);
  switch (kind_of(a)) {
    case Kind::json_doc: json_diff(read_json_file(a), read_json_file(b), o, "", sink); return;
    case Kind::hex: compare_hex(a, b, o, sink); return;
    case Kind::surface: compare_surface(read_surface(a.string()), read_surface(b.string()), o, sink); return;
    case Kind::vtk: {
      // A legacy VTK file holds hexes or a surface: a file without hexes is read as a surface.
      const hex::HexMesh ha = read_hex_mesh(a.string()), hb = read_hex_mesh(b.string());
      if (ha.hexes.empty() && hb.hexes.empty()) compare_surface(read_surface(a.string()), read_surface(b.string()), o, sink);
      else compare_hex(a, b, o, sink);
      return;
    }
    case Kind::skipped: return;
    case Kind::bytes:
      if (read_bytes(a) != read_bytes(b)) sink.add("file", "contents differ");
      return;
  }
}

// Regular files under `root`, relative, sorted.
std::set<std::string> files_under(const fs::path& root) {
  std::set<std::string> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(root, ec);
  if (ec) throw InputError(root.string(), 0, "cannot read directory: " + ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code e2;
    if (it->is_regular_file(e2)) out.insert(it->path().lexically_relative(root).generic_string());
  }
  if (ec) throw InputError(root.string(), 0, "cannot read directory: " + ec.message());
  return out;
}

}  // namespace

void compare_json(const nlohmann::json& a, const nlohmann::json& b, const CompareOptions& options, const std::string& file,
                  const std::string& where, std::vector<Difference>& out) {
  Sink sink(options, file, out);
  json_diff(a, b, options, where, sink);
}

std::vector<Difference> compare_paths(const std::string& a, const std::string& b, const CompareOptions& options) {
  std::error_code ec;
  for (const std::string& p : {a, b}) {
    if (!fs::exists(p, ec)) throw InputError(p, 0, "no such file or directory");
  }
  const bool da = fs::is_directory(a, ec), db = fs::is_directory(b, ec);
  if (da != db) throw InputError(da ? b : a, 0, std::string("is ") + (da ? "a file" : "a folder") + " but the other is not");
  std::vector<Difference> out;
  if (!da) {
    if (kind_of(a) != kind_of(b)) throw InputError(b, 0, "is not the same kind of file as " + a);
    if (kind_of(a) == Kind::skipped) throw InputError(a, 0, "pictures and HTML pages are not compared");
    compare_files(a, b, options, "", out);
    return out;
  }
  const std::set<std::string> fa = files_under(a), fb = files_under(b);
  for (const std::string& f : fa) {
    if (kind_of(f) == Kind::skipped) continue;
    if (!fb.count(f)) out.push_back({f, "file", "only in A"});
    else compare_files(fs::path(a) / f, fs::path(b) / f, options, f, out);
  }
  for (const std::string& f : fb) {
    if (kind_of(f) != Kind::skipped && !fa.count(f)) out.push_back({f, "file", "only in B"});
  }
  std::stable_sort(out.begin(), out.end(), [](const Difference& x, const Difference& y) { return x.file < y.file; });
  return out;
}

}  // namespace hexcycle::io
