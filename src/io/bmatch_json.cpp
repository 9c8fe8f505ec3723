#include "io/bmatch_json.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/errors.h"
#include "io/input_file.h"
#include "io/json_text.h"

namespace hexcycle::io {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw JobError(path, what); }

const json& need(const json& obj, const char* key, const std::string& path) {
  auto it = obj.find(key);
  if (it == obj.end()) fail((path == "/" ? "" : path) + "/" + key, "missing required key");
  return *it;
}

// Integral JSON number (an integer, or a float with an integral value) in [lo, hi].
std::int64_t integer(const json& j, const std::string& path, const char* what, std::int64_t lo, std::int64_t hi) {
  std::int64_t v;
  if (j.is_number_integer()) {
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(path, std::string(what) + " too large");
    v = j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    if (!std::isfinite(d) || d != std::floor(d)) fail(path, std::string(what) + " must be an integer, found " + quoted(j));
    if (d < -9.0e15 || d > 9.0e15) fail(path, std::string(what) + " out of range");
    v = static_cast<std::int64_t>(d);
  } else {
    fail(path, std::string(what) + " must be an integer, found " + quoted(j));
  }
  if (v < lo) fail(path, std::string(what) + " must be >= " + std::to_string(lo) + ", found " + std::to_string(v));
  if (v > hi) fail(path, std::string(what) + " must be <= " + std::to_string(hi) + ", found " + std::to_string(v));
  return v;
}

void only_keys(const json& obj, std::initializer_list<const char*> keys, const std::string& path) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* k : keys) ok = ok || it.key() == k;
    if (!ok) fail(path + "/" + it.key(), "unknown key");
  }
}

constexpr std::int64_t kMaxNodes = std::int64_t{1} << 31;
constexpr std::int64_t kMaxValue = std::int64_t{1} << 40;
constexpr double kMaxCost = 4.0e12;

}  // namespace

BmatchInstance parse_bmatch(const json& j) {
  if (!j.is_object()) fail("/", "the instance must be a JSON object");
  only_keys(j, {"nodes", "b", "edges"}, "");
  BmatchInstance inst;
  matching::Problem& p = inst.problem;
  p.num_nodes = static_cast<std::uint32_t>(integer(need(j, "nodes", "/"), "/nodes", "nodes", 0, kMaxNodes));
  const json& b = need(j, "b", "/");
  if (!b.is_array()) fail("/b", "must be an array");
  if (b.size() != p.num_nodes)
    fail("/b", "has " + std::to_string(b.size()) + " entries, expected nodes = " + std::to_string(p.num_nodes));
  p.b.resize(p.num_nodes);
  for (std::size_t v = 0; v < b.size(); ++v) p.b[v] = integer(b[v], "/b/" + std::to_string(v), "b", 0, kMaxValue);
  const json& edges = need(j, "edges", "/");
  if (!edges.is_array()) fail("/edges", "must be an array");
  p.edges.resize(edges.size());
  inst.cost_points.resize(edges.size());
  bool all_integer = true;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const std::string ep = "/edges/" + std::to_string(e);
    const json& je = edges[e];
    if (!je.is_object()) fail(ep, "an edge must be an object");
    only_keys(je, {"u", "v", "lower", "upper", "cost"}, ep);
    matching::Edge& ed = p.edges[e];
    const std::int64_t maxnode = static_cast<std::int64_t>(p.num_nodes) - 1;
    if (maxnode < 0) fail(ep + "/u", "node index out of range (the instance has no nodes)");
    ed.u = static_cast<std::uint32_t>(integer(need(je, "u", ep), ep + "/u", "node index", 0, maxnode));
    ed.v = static_cast<std::uint32_t>(integer(need(je, "v", ep), ep + "/v", "node index", 0, maxnode));
    ed.lower = integer(need(je, "lower", ep), ep + "/lower", "lower", 0, kMaxValue);
    ed.upper = integer(need(je, "upper", ep), ep + "/upper", "upper", 0, kMaxValue);
    if (ed.lower > ed.upper) fail(ep + "/lower", "lower " + std::to_string(ed.lower) + " > upper " + std::to_string(ed.upper));
    auto it = je.find("cost");
    if (it == je.end()) continue;
    const json& c = *it;
    const std::string cp = ep + "/cost";
    if (!c.is_array() || c.empty()) fail(cp, "must be a non-empty array of [x, cost] points");
    auto& pts = inst.cost_points[e];
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string pp = cp + "/" + std::to_string(i);
      if (!c[i].is_array() || c[i].size() != 2) fail(pp, "a cost point must be [x, cost]");
      const std::int64_t x = integer(c[i][0], pp + "/0", "x", -kMaxValue, kMaxValue);
      if (!c[i][1].is_number()) fail(pp + "/1", "cost must be a number, found " + quoted(c[i][1]));
      const double cv = c[i][1].get<double>();
      if (!std::isfinite(cv) || std::abs(cv) > kMaxCost) fail(pp + "/1", "cost must be finite and at most 4e12 in size");
      if (cv != std::floor(cv)) all_integer = false;
      if (i > 0 && x <= pts.back().first)
        fail(pp + "/0",
             "x must be strictly increasing (" + std::to_string(x) + " after " + std::to_string(pts.back().first) + ")");
      pts.push_back({x, cv});
    }
    if (pts.front().first != ed.lower) fail(cp + "/0/0", "the first point must have x = lower = " + std::to_string(ed.lower));
    if (pts.back().first != ed.upper)
      fail(cp + "/" + std::to_string(pts.size() - 1) + "/0", "the last point must have x = upper = " + std::to_string(ed.upper));
    for (std::size_t i = 2; i < pts.size(); ++i) {
      const auto &a = pts[i - 2], &m = pts[i - 1], &z = pts[i];
      const long double s1 = (static_cast<long double>(m.second) - a.second) / static_cast<long double>(m.first - a.first);
      const long double s2 = (static_cast<long double>(z.second) - m.second) / static_cast<long double>(z.first - m.first);
      if (s1 > s2 + 1e-12L * (1 + std::fabs(s2)))
        fail(cp + "/" + std::to_string(i - 1), "cost is not convex at this point (slope " +
                                                   std::to_string(static_cast<double>(s1)) + " then " +
                                                   std::to_string(static_cast<double>(s2)) + ")");
    }
  }
  inst.cost_scale = all_integer ? 1 : 1000000;
  for (std::size_t e = 0; e < p.edges.size(); ++e)
    for (const auto& [x, cv] : inst.cost_points[e])
      p.edges[e].cost.push_back({x, static_cast<std::int64_t>(std::llround(cv * static_cast<double>(inst.cost_scale)))});
  try {
    matching::validate_problem(p);  // e.g. convexity lost by rounding
  } catch (const std::invalid_argument& ex) {
    fail("/", ex.what());
  }
  return inst;
}

BmatchInstance read_bmatch(const std::string& file) {
  std::stringstream ss;
  if (file == "-") {
    ss << std::cin.rdbuf();
  } else {
    check_input_file(file, "b-matching instance");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file, 0, "cannot open b-matching instance");
    ss << in.rdbuf();
  }
  json j;
  try {
    j = parse_json(ss.str());
  } catch (const FormatError& e) {
    throw InputError(file, 0, e.what());
  }
  try {
    return parse_bmatch(j);
  } catch (const JobError& e) {
    throw JobError(file + ":" + e.path(), std::string(e.what()).substr(e.path().size() + 2));
  }
}

double bmatch_true_cost(const BmatchInstance& inst, const std::vector<std::int64_t>& x) {
  double total = 0;
  for (std::size_t e = 0; e < x.size(); ++e) {
    const auto& pts = inst.cost_points[e];
    if (pts.empty()) continue;
    for (std::size_t i = 1; i < pts.size(); ++i)
      if (x[e] <= pts[i].first) {
        const auto &a = pts[i - 1], &b = pts[i];
        total += a.second + (b.second - a.second) * static_cast<double>(x[e] - a.first) / static_cast<double>(b.first - a.first);
        break;
      }
    if (pts.size() == 1) total += pts[0].second;
  }
  return total;
}

nlohmann::ordered_json bmatch_solution_json(const BmatchInstance& inst, const matching::Solution& s) {
  nlohmann::ordered_json j;
  if (s.status != matching::Status::Optimal) {
    j["status"] = "infeasible";
    return j;
  }
  j["status"] = "optimal";
  const double c = bmatch_true_cost(inst, s.x);
  if (c == std::floor(c) && std::abs(c) < 9.0e15) j["cost"] = static_cast<std::int64_t>(c);
  else j["cost"] = c;
  j["x"] = s.x;
  return j;
}

}  // namespace hexcycle::io
