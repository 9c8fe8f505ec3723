#include "io/json_text.h"

#include "core/errors.h"

namespace hexcycle::io {

namespace {

// A message cut to `n` characters (a 100,000-digit number is not worth printing).
std::string cut(const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n) + "…"; }

}  // namespace

nlohmann::json parse_json(const std::string& text) {
  using nlohmann::json;
  const json::parser_callback_t depth = [](int d, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) && d >= kMaxJsonDepth) {
      throw FormatError("not valid JSON: arrays and objects nested deeper than " + std::to_string(kMaxJsonDepth));
    }
    return true;
  };
  try {
    return json::parse(text, depth);
  } catch (const json::exception& e) {
    throw FormatError("not valid JSON: " + cut(e.what(), 300));
  }
}

std::string quoted(const nlohmann::json& value) { return cut(value.dump(), 60); }

}  // namespace hexcycle::io
