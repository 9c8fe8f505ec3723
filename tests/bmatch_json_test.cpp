// Tests for the `hexcycle bmatch` JSON front end: parsing, cost scaling, solution JSON, and the
// real binary on bad inputs (exit 2, message naming the JSON path).
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "core/errors.h"
#include "io/bmatch_json.h"

using nlohmann::json;
using namespace hexcycle;

namespace {

const char* kExample = R"({"nodes": 3, "b": [4, 2, 2],
 "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 3], [1, 0], [2, 1]]},
           {"u": 0, "v": 0, "lower": 0, "upper": 5},
           {"u": 0, "v": 2, "lower": 0, "upper": 2},
           {"u": 1, "v": 2, "lower": 0, "upper": 2, "cost": [[0, 0], [2, 4]]}]})";

std::string path_of_error(const std::string& text) {
  try {
    io::parse_bmatch(json::parse(text));
  } catch (const JobError& e) {
    return e.path();
  }
  return "<no error>";
}

struct Run {
  int code;
  std::string out, err;
};

std::string slurp(const std::string& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Run run_binary(const std::string& instance_text) {
  static int counter = 0;
  const std::string base = "/tmp/hexcycle_bmatch_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  {
    std::ofstream o(base + ".json");
    o << instance_text;
  }
  const std::string cmd = std::string(HEXCYCLE_BINARY) + " bmatch " + base + ".json > " + base + ".out 2> " + base + ".err";
  const int st = std::system(cmd.c_str());
  Run r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(base + ".out"), slurp(base + ".err")};
  std::remove((base + ".json").c_str());
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

}  // namespace

TEST_CASE("parse the DESIGN example and solve it") {
  const io::BmatchInstance inst = io::parse_bmatch(json::parse(kExample));
  CHECK(inst.problem.num_nodes == 3);
  CHECK(inst.problem.edges.size() == 4);
  CHECK(inst.cost_scale == 1);
  const matching::Solution s = matching::solve_bmatching(inst.problem);
  REQUIRE(s.status == matching::Status::Optimal);
  CHECK(matching::verify(inst.problem, s).ok);
  const json out = io::bmatch_solution_json(inst, s);
  CHECK(out["status"] == "optimal");
  // x01 = 1 (cost 0) needs x12 = 1 (cost 2) or x02 ... best: x01=1, x02=1, x12=1, loop=1: cost 2;
  // or x01=2 (1), x12=0, x02=2 (0), loop 0: cost 1.
  CHECK(out["cost"] == 1);
  CHECK(out["x"].size() == 4);
}

TEST_CASE("non-integer costs are scaled by 10^6 and the true cost is reported") {
  const io::BmatchInstance inst = io::parse_bmatch(json::parse(
      R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 1, "cost": [[0, 0], [1, 0.25]]}]})"));
  CHECK(inst.cost_scale == 1000000);
  const matching::Solution s = matching::solve_bmatching(inst.problem);
  const json out = io::bmatch_solution_json(inst, s);
  CHECK(out["cost"].get<double>() == doctest::Approx(0.25));
}

TEST_CASE("bad inputs name the JSON path") {
  CHECK(path_of_error(R"({"b": [], "edges": []})") == "/nodes");
  CHECK(path_of_error(R"({"nodes": 1, "b": [0]})") == "/edges");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1, -1], "edges": []})") == "/b/1");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1], "edges": []})") == "/b");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "upper": 1}]})") == "/edges/0/lower");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 2, "lower": 0, "upper": 1}]})") == "/edges/0/v");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 2, "upper": 1}]})") == "/edges/0/lower");
  CHECK(
      path_of_error(
          R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [1, 5], [2, 6]]}]})") ==
      "/edges/0/cost/1");
  CHECK(
      path_of_error(
          R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [2, 5], [1, 6]]}]})") ==
      "/edges/0/cost/2/0");
  CHECK(path_of_error(
            R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [1, 5]]}]})") ==
        "/edges/0/cost/1/0");
  CHECK(path_of_error(
            R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[1, 0], [2, 5]]}]})") ==
        "/edges/0/cost/0/0");
  CHECK(
      path_of_error(
          R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [1.5, 1], [2, 5]]}]})") ==
      "/edges/0/cost/1/0");
  CHECK(path_of_error(R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 1, "colour": 3}]})") ==
        "/edges/0/colour");
  CHECK(path_of_error(
            R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 1, "cost": [[0, "a"], [1, 0]]}]})") ==
        "/edges/0/cost/0/1");
}

TEST_CASE("instances that used to crash or print whole: deep nesting, number overflow, huge literals") {
  // 200,000 nested arrays overflowed the stack while the message was built.
  const std::string deep = "{\"nodes\": " + std::string(200000, '[') + std::string(200000, ']') + ", \"b\": [], \"edges\": []}";
  Run r = run_binary(deep);
  CHECK(r.code == 2);
  CHECK(r.err.find("nested deeper than 64") != std::string::npos);
  r = run_binary(R"({"nodes": 1e309, "b": [], "edges": []})");
  CHECK(r.code == 2);
  CHECK(r.err.find("number overflow") != std::string::npos);
  // A 100,000-digit literal: refused, and not printed whole.
  r = run_binary("{\"nodes\": 1" + std::string(100000, '0') + ", \"b\": [], \"edges\": []}");
  CHECK(r.code == 2);
  CHECK(r.err.size() < 1000);
  r = run_binary("{\"nodes\": 2, \"b\": [1, 1], \"edges\": [{\"u\": 0, \"v\": 1, \"lower\": 0, \"upper\": \"" +
                 std::string(100000, 'x') + "\"}]}");
  CHECK(r.code == 2);
  CHECK(r.err.find("/edges/0/upper") != std::string::npos);
  CHECK(r.err.size() < 1000);
}

TEST_CASE("the binary: optimal, infeasible, and bad inputs exit 2 naming the path") {
  Run ok = run_binary(kExample);
  CHECK(ok.code == 0);
  INFO(ok.err);
  const json j = json::parse(ok.out);
  CHECK(j["status"] == "optimal");
  CHECK(j["cost"] == 1);

  Run inf = run_binary(
      R"({"nodes": 3, "b": [1, 1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 1}, {"u": 1, "v": 2, "lower": 0, "upper": 1}, {"u": 0, "v": 2, "lower": 0, "upper": 1}]})");
  CHECK(inf.code == 0);
  CHECK(inf.out == "{\"status\":\"infeasible\"}\n");
  CHECK(ok.out.rfind("{\"status\":\"optimal\",\"cost\":1,\"x\":[", 0) == 0);

  struct Bad {
    const char* text;
    const char* path;
  };
  const Bad bad[] = {
      {R"({"nodes": 2, "b": [1, 1]})", "/edges: missing required key"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0}]})", "/edges/0/upper: missing required key"},
      {R"({"nodes": 2, "b": [1, -1], "edges": []})", "/b/1"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 2, "upper": 1}]})", "/edges/0/lower"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [1, 5], [2, 6]]}]})",
       "/edges/0/cost/1"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [2, 5], [1, 6]]}]})",
       "/edges/0/cost/2/0"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [1, 5]]}]})",
       "/edges/0/cost/1/0"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 3, "v": 1, "lower": 0, "upper": 2}]})", "/edges/0/u"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 0], [0.5, 1], [2, 5]]}]})",
       "/edges/0/cost/1/0"},
      {R"({"nodes": 2, "b": [1, 1], "edges": [ )", "not valid JSON"},
  };
  for (const Bad& b : bad) {
    CAPTURE(b.text);
    const Run r = run_binary(b.text);
    CHECK(r.code == 2);
    CHECK(r.err.find(b.path) != std::string::npos);
    CHECK(r.out.empty());
  }
}
