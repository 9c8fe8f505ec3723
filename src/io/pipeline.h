#pragma once
// The stages applied to one closed surface component, shared by `hexcycle run` and
// `hexcycle mesh`: checks → quadrangulate (§3.4) → cancel (§3.1) → refine (§3.2) → hex (§2).
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "hex/mesh_component.h"
#include "io/job.h"
#include "io/model.h"
#include "surface/density.h"
#include "surface/refine.h"

namespace hexcycle::io {

struct ComponentOutcome {
  SurfaceMesh surface;                          // the final quad surface (the hex mesh's boundary)
  std::optional<hex::MeshComponentResult> hex;  // when the hex stage ran and succeeded
  nlohmann::json json;                          // the component's report entry
  bool failed = false;                          // MeshingError in some stage (reported in json)
};

// The job's density as the surface stage's field for one component; "input" samples the sizes of
// `input` (the component as loaded). O(#attractors), O(n) for "input".
surface::DensityField density_field(const DensitySpec& spec, const SurfaceMesh& input);

// Runs the stages on one component. Bad input the stages cannot repair (or may not, with
// stages.surface.modify false) throws InputError naming `source`; a component that fails to
// mesh is returned with failed = true and the stage and reason in json. `group` tags its hexes.
ComponentOutcome process_component(const SurfaceComponent& component, const std::string& source, const Job& job,
                                   int group);

// Lemma 5: an elimination order of the refined mesh rr.mesh — the refinement's curves in
// reverse insertion order (Scheme::inserted of them), completed by a perfect scheme of `coarse`
// found by the combinatorial search (cheap on a coarse mesh). If that search fails (logged, and
// in *report), the coarse chords follow in id order; the order also carries `coarse` and the
// coarse quad of every refined quad, so that the hex stage can peel the curves and glue any
// complex of the coarse mesh (hex::lemma5_complex). O(search on coarse + size of coarse).
// `warn`: log a missing coarse scheme as a warning (false: at debug level).
hex::Scheme lemma5_scheme(const SurfaceMesh& coarse, const surface::RefineResult& rr, const hex::SearchOptions& search,
                          const std::string& name, nlohmann::json* report, bool warn = true);

// Options of the hex stage for one component. O(1).
hex::HexOptions hex_options(const HexStageOptions& stage, const std::string& component, int group);

// Quality figures as JSON: the paper's Table 1 values, histograms, worst hexes and, under
// "verdict", the Verdict-compatible ones. The one JSON shape of `quality`, `mesh` and reports. O(bins).
nlohmann::json quality_json(const hex::QualitySummary& s);

// The hex stage's figures for the report (seconds only with `timings`). O(histogram).
nlohmann::json hex_result_json(const hex::MeshComponentResult& r, bool timings);

}  // namespace hexcycle::io
