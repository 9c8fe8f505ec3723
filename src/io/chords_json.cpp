#include "io/chords_json.h"

namespace hexcycle::io {

nlohmann::json chords_json(const SurfaceMesh& mesh, const ChordSet& set, bool with_pairs) {
  nlohmann::json j;
  j["quads"] = mesh.num_faces();
  nlohmann::json list = nlohmann::json::array();
  for (const Chord& c : set.chords) {
    nlohmann::json cj;
    cj["length"] = c.length();
    cj["self_crossings"] = c.self_crossings;
    cj["first_edge"] = SurfaceMesh::edge(c.crossed.front()).idx();
    if (!c.simple()) {
      nlohmann::json q = nlohmann::json::array();
      for (FaceId f : c.self_crossing_quads) q.push_back(f.idx());
      cj["self_crossing_quads"] = std::move(q);
    }
    list.push_back(std::move(cj));
  }
  j["num_chords"] = set.chords.size();
  j["chords"] = std::move(list);
  j["self_intersecting"] = set.self_intersecting();
  j["crossing_pairs"] = set.crossings.size();
  if (with_pairs) {
    nlohmann::json pairs = nlohmann::json::array();
    for (const ChordCrossing& p : set.crossings) pairs.push_back({p.a, p.b, p.count});
    j["crossings"] = std::move(pairs);
  }
  return j;
}

nlohmann::json chords_json(const std::vector<const SurfaceMesh*>& meshes, bool with_pairs) {
  nlohmann::json all{
      {"quads", 0}, {"num_chords", 0}, {"chords", nlohmann::json::array()}, {"self_intersecting", 0}, {"crossing_pairs", 0}};
  if (with_pairs) all["crossings"] = nlohmann::json::array();
  std::size_t offset = 0;
  for (std::size_t c = 0; c < meshes.size(); ++c) {
    const ChordSet set = compute_chords(*meshes[c]);
    nlohmann::json j = chords_json(*meshes[c], set, with_pairs);
    all["quads"] = all["quads"].get<std::size_t>() + j["quads"].get<std::size_t>();
    all["num_chords"] = all["num_chords"].get<std::size_t>() + set.chords.size();
    all["self_intersecting"] = all["self_intersecting"].get<std::size_t>() + set.self_intersecting();
    all["crossing_pairs"] = all["crossing_pairs"].get<std::size_t>() + set.crossings.size();
    for (auto& cj : j["chords"]) {
      cj["component"] = c;
      all["chords"].push_back(std::move(cj));
    }
    if (with_pairs) {
      for (const ChordCrossing& p : set.crossings) all["crossings"].push_back({p.a + offset, p.b + offset, p.count});
    }
    offset += set.chords.size();
  }
  return all;
}

}  // namespace hexcycle::io
