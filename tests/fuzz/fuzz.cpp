// hexcycle_fuzz: structure-aware mutations of every input hexcycle reads — the surface formats
// (ASCII and binary), the hex mesh formats, jobs, b-matching instances and DIMACS max-flow files — fed to the same
// functions the commands call. An input may be accepted or refused with InputError, JobError or
// FormatError; any other exception is a finding, and a crash or a sanitizer report stops the run
// (the case in progress is then in DIR/current.EXT and `--target T --case K` reproduces it).
//   hexcycle_fuzz [--cases N] [--seed S] [--target NAME] [--case K] [--dir DIR] [--corpus DIR]
// --corpus runs the kept inputs of DIR/<target>/ first (the regression cases of earlier findings).
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/chords.h"
#include "core/errors.h"
#include "flow/maxflow.h"
#include "hex/quality.h"
#include "io/bmatch_json.h"
#include "io/dimacs.h"
#include "io/hex_io.h"
#include "io/job.h"
#include "io/model.h"
#include "io/surface_io.h"
#include "matching/bmatching.h"

#ifndef HEXCYCLE_SOURCE_DIR
#define HEXCYCLE_SOURCE_DIR "."
#endif

using namespace hexcycle;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Target {
  std::string name;
  std::string ext;                              // the extension the reader dispatches on
  std::vector<std::string> seeds;               // well-formed inputs to mutate
  std::vector<std::string> vocabulary;          // keywords and lines of the format, inserted whole
  std::function<void(const std::string&)> run;  // reads (and uses) the file as the command would
};

// Values that have broken readers: out of range, overflowing, not numbers, huge literals.
const std::vector<std::string> kExtremes = {"0",
                                            "-1",
                                            "1e309",
                                            "-1e309",
                                            "nan",
                                            "inf",
                                            "4294967297",
                                            "2147483648",
                                            "9223372036854775808",
                                            "-9223372036854775809",
                                            "1e-300",
                                            "1.5",
                                            "-0",
                                            "1" + std::string(300, '0'),
                                            "0x10",
                                            "1e100",
                                            "65536",
                                            "4294967295",
                                            "\"x\"",
                                            "[]",
                                            "{}",
                                            "null",
                                            "true"};

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < s.size()) {
    const std::size_t nl = s.find('\n', at);
    const std::size_t end = nl == std::string::npos ? s.size() : nl + 1;
    out.push_back(s.substr(at, end - at));
    at = end;
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l;
  return s;
}

// Positions [begin, end) of the number tokens of s.
std::vector<std::pair<std::size_t, std::size_t>> numbers_of(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < s.size();) {
    const bool start = (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '-') &&
                       (i == 0 || !std::isalnum(static_cast<unsigned char>(s[i - 1])));
    if (!start) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == 'e' || s[j] == 'E' ||
                            s[j] == '-' || s[j] == '+'))
      ++j;
    out.emplace_back(i, j);
    i = j;
  }
  return out;
}

// One mutation of `s`, chosen by `rng`.
std::string mutate(std::string s, const Target& t, std::mt19937_64& rng) {
  const auto pick = [&](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  std::vector<std::string> lines = lines_of(s);
  switch (rng() % 10) {
    case 0: {  // a byte replaced
      if (s.empty()) return s;
      static const char junk[] = {'\0', '\n', ' ', '-', '9', 'x', '.', '[', '{', '"', '#', '$', '\xff', 'e'};
      s[pick(s.size())] = junk[pick(sizeof junk)];
      return s;
    }
    case 1: {  // a block of lines repeated (a section written twice)
      if (lines.empty()) return s;
      const std::size_t a = pick(lines.size()), k = 1 + pick(std::min<std::size_t>(8, lines.size() - a));
      const std::vector<std::string> block(lines.begin() + static_cast<long>(a), lines.begin() + static_cast<long>(a + k));
      lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), block.begin(), block.end());
      return joined(lines);
    }
    case 2: {  // a block of lines removed
      if (lines.empty()) return s;
      const std::size_t a = pick(lines.size()), k = 1 + pick(std::min<std::size_t>(4, lines.size() - a));
      lines.erase(lines.begin() + static_cast<long>(a), lines.begin() + static_cast<long>(a + k));
      return joined(lines);
    }
    case 3:
    case 4: {  // a number replaced by an extreme value
      const auto nums = numbers_of(s);
      if (nums.empty()) return s;
      const auto [b, e] = nums[pick(nums.size())];
      return s.substr(0, b) + kExtremes[pick(kExtremes.size())] + s.substr(e);
    }
    case 5: {  // two lines swapped
      if (lines.size() < 2) return s;
      std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      return joined(lines);
    }
    case 6:  // cut short
      return s.substr(0, pick(s.size() + 1));
    case 7: {  // a keyword or line of the format inserted
      if (t.vocabulary.empty()) return s;
      lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), t.vocabulary[pick(t.vocabulary.size())] + "\n");
      return joined(lines);
    }
    case 8: {  // a section (a keyword line and the lines up to the next one) written again after a later section
      const auto keyword = [&](std::size_t i) {
        const std::size_t c = lines[i].find_first_not_of(" \t");
        return c != std::string::npos && (std::isalpha(static_cast<unsigned char>(lines[i][c])) || lines[i][c] == '$');
      };
      std::vector<std::size_t> starts;
      for (std::size_t i = 0; i < lines.size(); ++i) {
        if (keyword(i)) starts.push_back(i);
      }
      if (starts.empty()) return s;
      const std::size_t k = pick(starts.size());
      const std::size_t a = starts[k], b = k + 1 < starts.size() ? starts[k + 1] : lines.size();
      const std::vector<std::string> section(lines.begin() + static_cast<long>(a), lines.begin() + static_cast<long>(b));
      const std::size_t at =
          k + 1 + pick(starts.size() - k) < starts.size() ? starts[k + 1 + pick(starts.size() - k - 1)] : lines.size();
      lines.insert(lines.begin() + static_cast<long>(std::max(at, b)), section.begin(), section.end());
      return joined(lines);
    }
    default: {  // a number nested in brackets (JSON), up to deep
      const auto nums = numbers_of(s);
      if (nums.empty()) return s;
      const auto [b, e] = nums[pick(nums.size())];
      const std::size_t depth = 1 + pick(rng() % 4 == 0 ? 200000 : 100);
      return s.substr(0, b) + std::string(depth, '[') + s.substr(b, e - b) + std::string(depth, ']') + s.substr(e);
    }
  }
}

std::vector<std::string> seeds_in(const std::vector<std::string>& files) {
  std::vector<std::string> out;
  for (const std::string& f : files) out.push_back(slurp(fs::path(HEXCYCLE_SOURCE_DIR) / f));
  return out;
}

std::vector<Target> targets() {
  const auto surface = [](const std::string& path) {
    const io::LoadedModel m = io::load_model_file("fuzz", path, {});
    for (const io::SurfaceComponent& c : m.components) {
      if (c.mesh.is_quad_mesh()) (void)compute_chords(c.mesh);  // as `hexcycle chords`
    }
  };
  const auto hexes = [](const std::string& path) {
    io::HexBoundary b;
    const hex::HexMesh m = io::read_hex_mesh(path, &b);
    (void)hex::mesh_quality(m);  // as `hexcycle quality`
  };
  const std::string d = "tests/data/io/";
  std::vector<Target> t;
  // Assemblies: two unit cubes sharing a side, as regions (the side in both groups) and as our
  // own surface output writes them (the side once, in the interface group a|b).
  std::vector<std::string> obj_seeds = seeds_in({d + "box_1x1x1.obj", "models/block.obj"});
  const std::string cube_points =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nv 2 0 0\nv 2 1 0\nv 2 0 1\nv 2 1 1\n";
  const std::string cube_a = "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\n";
  const std::string cube_b = "f 2 3 10 9\nf 6 11 12 7\nf 2 9 11 6\nf 3 7 12 10\nf 9 10 12 11\n";
  obj_seeds.push_back(cube_points + "g a\n" + cube_a + "f 2 3 7 6\ng b\n" + cube_b + "f 2 6 7 3\n");
  obj_seeds.push_back(cube_points + "g a\n" + cube_a + "g b\n" + cube_b + "g a|b\nf 2 3 7 6\n");
  t.push_back({"obj",
               ".obj",
               obj_seeds,
               {"v 1 2 3", "f 1 2 3 4", "f 1 2", "g x", "o y", "usemtl z", "vt 0 0", "f 1/1/1 2/2/2 3/3/3", "g a|b", "g a"},
               surface});
  t.push_back({"off", ".off", seeds_in({d + "box_1x1x1.off"}), {"OFF", "COFF", "4 4 0", "3 0 1 2", "8 6 12"}, surface});
  t.push_back({"msh",
               ".msh",
               seeds_in({d + "box_1x1x1.msh", d + "gmsh_boss22.msh", "tests/data/assembly/two_boxes.msh"}),
               {"$Nodes", "$EndNodes", "$Elements", "$EndElements", "$MeshFormat", "4.1 0 8", "2.2 0 8", "$PhysicalNames",
                "$Entities", "1 3 4 1 2 3 4", "2 2 0 5 0"},
               surface});
  std::vector<std::string> vtk_surfaces = seeds_in({d + "box_1x1x1.vtk"});
  vtk_surfaces.push_back(
      "# vtk DataFile Version 3.0\nbox\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n"
      "1 0 1\n1 1 1\n0 1 1\nCELLS 6 30\n4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\nCELL_TYPES "
      "6\n9\n9\n9\n9\n"
      "9\n9\nCELL_DATA 6\nSCALARS group int 1\nLOOKUP_TABLE default\n1\n1\n2\n2\n3\n3\n");
  t.push_back(
      {"vtk",
       ".vtk",
       vtk_surfaces,
       {"CELL_TYPES 2", "CELLS 1 5", "POINTS 3 float", "POLYGONS 1 5", "CELL_DATA 6", "POINT_DATA 8", "SCALARS group int 1",
        "LOOKUP_TABLE default", "FIELD f 1", "OFFSETS vtktypeint64", "CONNECTIVITY vtktypeint64", "METADATA"},
       surface});
  const std::string x = d + "interop/";
  t.push_back({"stl",
               ".stl",
               seeds_in({x + "gmsh_ascii.stl", x + "gmsh_binary.stl"}),
               {"solid a", "endsolid a", "facet normal 0 0 1", "outer loop", "vertex 0 0 0", "endloop", "endfacet"},
               surface});
  t.push_back({"ply",
               ".ply",
               seeds_in({x + "meshio_binary.ply", x + "big_endian.ply"}),
               {"ply", "format ascii 1.0", "format binary_big_endian 1.0", "element vertex 3", "element face 1",
                "property list uchar int vertex_indices", "property float x", "end_header", "3 0 1 2"},
               surface});
  t.push_back({"vtu",
               ".vtu",
               seeds_in({x + "meshio_zlib.vtu", x + "meshio_base64.vtu", x + "raw_appended.vtu"}),
               {"<AppendedData encoding=\"raw\">", "<DataArray type=\"Int32\" Name=\"offsets\" format=\"binary\">",
                "AAAAAAAAAAA=", "</DataArray>", "<Piece NumberOfPoints=\"3\" NumberOfCells=\"1\">",
                "<VTKFile type=\"UnstructuredGrid\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">"},
               surface});
  t.push_back({"vtk-bin",
               ".vtk",
               seeds_in({x + "meshio_binary.vtk", x + "gmsh_binary.vtk"}),
               {"BINARY", "POINTS 3 double", "CELLS 1 5", "CELL_TYPES 1", "OFFSETS vtktypeint64", "CONNECTIVITY vtktypeint64",
                "CELL_DATA 1", "SCALARS group int 1"},
               surface});
  t.push_back({"msh-bin",
               ".msh",
               seeds_in({x + "gmsh_binary22.msh", x + "gmsh_binary41.msh", x + "meshio_binary41.msh"}),
               {"$Nodes", "$EndNodes", "$Elements", "$EndElements", "4.1 1 8", "2.2 1 8", "4.1 1 4", "$Entities",
                "$PhysicalNames", "1\n2 1 \"a\""},
               surface});
  t.push_back({"hex-vtk",
               ".vtk",
               seeds_in({d + "hex_2x1x1.vtk"}),
               {"CELL_TYPES 2", "CELLS 1 9", "12", "POINTS 8 double", "CELL_DATA 2", "SCALARS group int 1"},
               hexes});
  t.push_back(
      {"hex-vtu",
       ".vtu",
       seeds_in({d + "hex_2x1x1.vtu"}),
       {"<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">", "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">",
        "</DataArray>", "<Cells>", "</Points>", "<!-- x -->"},
       hexes});
  t.push_back({"hex-msh",
               ".msh",
               seeds_in({d + "hex_2x1x1.msh", d + "gmsh_hex_box22.msh", d + "gmsh_hex_box41.msh"}),
               {"$Nodes", "$EndNodes", "$Elements", "$EndElements", "1 5 2 1 1 1 2 3 4 5 6 7 8", "3 1 0 2"},
               hexes});
  t.push_back({"hex-mesh",
               ".mesh",
               seeds_in({d + "hex_2x1x1.mesh"}),
               {"Vertices", "Hexahedra", "Quadrilaterals", "End", "MeshVersionFormatted 2", "Dimension 3", "2"},
               hexes});
  t.push_back(
      {"job",
       ".json",
       {R"({"name": "j", "components": [{"name": "a", "file": "a.obj", "groups": [1, 2]}, {"shape": {"type": "box", "cells": [2, 3, 4], "size": [1, 2, 3]}}],
 "density": {"type": "uniform", "size": 0.2, "groups": {"3": 0.1}, "attractors": [{"type": "point", "center": [1, 1, 1], "radius": 0.15, "size": 0.05, "growth": 1.3}, {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "size": 0.1}]},
 "stages": {"load": {"fix_orientation": true}, "surface": {"sparsify": "auto", "sparsify_tolerance": 0.25, "remesh_alt": [2.5, 3], "cancel": "collapse", "smooth_sweeps": 10},
            "hex": {"pillow": "auto", "sweeps": 40, "search_checks": 1000000, "valence_weight": 1, "sharp_angle": 30}},
 "output": {"directory": "out", "surface": ["obj", "vtk"], "hex": ["vtu", "msh"], "report": true, "timings": false}, "limits": {"max_quads": 1e7}})",
        R"({"components": [{"shape": {"type": "sphere", "cells": [4], "size": [1.0]}}], "density": {"type": "input", "scale": 0.5}})"},
       {"\"components\": [],", "\"stages\": {\"hex\": {\"sweeps\": 4294967297}},", "\"name\": \"a\\u0000b\","},
       [](const std::string& path) {
         io::Job j = io::load_job(path);
         io::apply_stage_settings(j, {"hex.sweeps=12", "surface.sparsify=never"});
       }});
  t.push_back(
      {"bmatch",
       ".json",
       {R"({"nodes": 3, "b": [4, 2, 2], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 2, "cost": [[0, 3], [1, 0], [2, 1]]},
 {"u": 0, "v": 0, "lower": 0, "upper": 5}, {"u": 0, "v": 2, "lower": 0, "upper": 2}, {"u": 1, "v": 2, "lower": 0, "upper": 2, "cost": [[0, 0], [2, 4]]}]})",
        R"({"nodes": 4, "b": [1, 1, 1, 1], "edges": [{"u": 0, "v": 1, "lower": 0, "upper": 1, "cost": [[0, 0], [1, 2.5]]}, {"u": 2, "v": 3, "lower": 0, "upper": 1}, {"u": 1, "v": 2, "lower": 0, "upper": 1, "cost": [[0, 1], [1, -1]]}]})"},
       {"{\"u\": 0, \"v\": 0, \"lower\": 0, \"upper\": 1000000000000},"},
       [](const std::string& path) {
         const io::BmatchInstance inst = io::read_bmatch(path);
         if (inst.problem.num_nodes <= 64) (void)matching::solve_bmatching(inst.problem);
       }});
  t.push_back({"dimacs",
               ".max",
               {"c example\np max 4 5\nn 1 s\nn 4 t\na 1 2 3\na 1 3 2\na 2 3 1\na 2 4 2\na 3 4 3\n"},
               {"p max 4 1000000000000000000", "n 2 s", "n 3 t", "a 1 4 9223372036854775807", "a 4 1 0", "c x"},
               [](const std::string& path) {
                 // What `hexcycle maxflow` runs, its certificate checked, and the flow beside it.
                 const flow::FlowProblem p = io::read_dimacs_max(path);
                 const flow::CutResult c = flow::min_cut(p, true);
                 if (const std::string why = flow::verify_cut(p, c); !why.empty()) throw std::logic_error(why);
                 if (flow::max_flow(p).value != c.value) throw std::logic_error("min_cut and max_flow differ");
               }});
  return t;
}

// Runs `text` through the target; returns "" when it was accepted (counted in *accepted) or
// refused as bad input, else what went wrong.
std::string attempt(const Target& t, const fs::path& file, const std::string& text, std::size_t* accepted) {
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
  }
  try {
    t.run(file.string());
    ++*accepted;
  } catch (const InputError&) {
  } catch (const JobError&) {
  } catch (const FormatError&) {
  } catch (const std::exception& e) {
    return std::string("unexpected exception: ") + e.what();
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  long long cases = 1000, only_case = -1;
  std::uint64_t seed = 1;
  std::string only, corpus;
  fs::path dir = fs::temp_directory_path() / ("hexcycle_fuzz_" + std::to_string(::getpid()));
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--cases") cases = std::stoll(value());
    else if (a == "--seed") seed = std::stoull(value());
    else if (a == "--target") only = value();
    else if (a == "--case") only_case = std::stoll(value());
    else if (a == "--dir") dir = value();
    else if (a == "--corpus") corpus = value();
    else {
      std::fprintf(stderr, "usage: hexcycle_fuzz [--cases N] [--seed S] [--target NAME] [--case K] [--dir DIR] [--corpus DIR]\n");
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::off);  // the readers' warnings (orientation fixed) would flood the output
  fs::create_directories(dir);
  std::size_t findings = 0, total = 0;
  for (const Target& t : targets()) {
    if (!only.empty() && t.name != only) continue;
    const fs::path file = dir / ("current" + t.ext);
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t run = 0, accepted = 0;
    const auto check = [&](const std::string& text, const std::string& what) {
      ++run;
      const std::string bad = attempt(t, file, text, &accepted);
      if (!bad.empty()) {
        ++findings;
        const fs::path keep = dir / ("finding_" + t.name + "_" + std::to_string(findings) + t.ext);
        fs::copy_file(file, keep, fs::copy_options::overwrite_existing);
        std::printf("FINDING %s %s: %s (input kept in %s)\n", t.name.c_str(), what.c_str(), bad.c_str(), keep.c_str());
      }
    };
    if (!corpus.empty() && fs::is_directory(fs::path(corpus) / t.name)) {
      std::vector<fs::path> kept;
      for (const auto& e : fs::directory_iterator(fs::path(corpus) / t.name)) kept.push_back(e.path());
      std::sort(kept.begin(), kept.end());
      for (const fs::path& p : kept) check(slurp(p), p.filename().string());
    }
    for (long long k = 0; k < cases; ++k) {
      if (only_case >= 0 && k != only_case) continue;
      // Each case from its own generator, so that --target T --case K repeats it alone.
      std::mt19937_64 rng(seed * 1000003 + std::hash<std::string>{}(t.name) + static_cast<std::uint64_t>(k) * 7919);
      std::string text = t.seeds[rng() % t.seeds.size()];
      const int n = 1 + static_cast<int>(rng() % 3);
      for (int m = 0; m < n; ++m) text = mutate(std::move(text), t, rng);
      check(text, "case " + std::to_string(k));
    }
    total += run;
    std::printf("%-9s %8zu inputs (%zu accepted) in %.1f s\n", t.name.c_str(), run, accepted,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::error_code ec;
  if (findings == 0) fs::remove_all(dir, ec);
  std::printf("%zu inputs, %zu findings\n", total, findings);
  return findings == 0 ? 0 : 1;
}
