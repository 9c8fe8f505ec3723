#pragma once
// Parsing the JSON we read (jobs, b-matching instances) within bounds, and quoting values in
// messages without printing a huge one whole.
#include <string>

#include <nlohmann/json.hpp>

#include "io/limits.h"

namespace hexcycle::io {

// Parses `text`. Throws FormatError ("not valid JSON: …", at most about 300 characters) for a
// syntax error, a number out of range (1e309) or nesting deeper than kMaxJsonDepth. O(size).
nlohmann::json parse_json(const std::string& text);

// `value` as JSON text, cut to about 60 characters with "…" when longer. O(size of value).
std::string quoted(const nlohmann::json& value);

}  // namespace hexcycle::io
