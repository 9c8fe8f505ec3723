#pragma once
// report.json's entries, built from the pipeline's typed results (the schema is documented in
// docs/method.md, stage by stage). Seconds only with `timings` (they are not byte-stable).
#include <nlohmann/json.hpp>

#include "hex/quality.h"
#include "pipeline/component.h"
#include "pipeline/hex_stage.h"
#include "pipeline/surface_report.h"

namespace hexcycle::io {

// Quality figures: the paper's Table 1 values, histograms, worst hexes and, under "verdict", the
// Verdict-compatible ones. The one JSON shape of `quality`, `mesh` and reports. O(bins).
nlohmann::json quality_json(const hex::QualitySummary& s);

// The surface stage's entry (report.json's component "surface"). O(size of the report).
nlohmann::json surface_json(const pipeline::SurfaceReport& r, bool timings);

// The hex stage's entry of a meshed component. Precondition: r.mesh. O(histogram).
nlohmann::json hex_result_json(const pipeline::HexStageResult& r, bool timings);

// A component's entry: name, source, input, chords, surface, hex, status, failure, cancel attempts.
nlohmann::json component_json(const pipeline::ComponentResult& r, const std::string& name, const std::string& source,
                              bool timings);

}  // namespace hexcycle::io
