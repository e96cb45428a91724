// Reading content files, and parsing their JSON with a located message. Private to sim.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/status.h"

namespace sim {

/// The whole file as text, or NotFound naming the path.
inline Result<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::NotFound, path + ": cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Parses JSON text; a syntax error names `where` and nlohmann's line and column. nlohmann's
/// exception is caught here: nothing escapes sim.
inline Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& where) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() reads "[json.exception.parse_error.101] parse error at line 3, column 7: ..."
    const std::string msg = e.what();
    const size_t at = msg.find("parse error");
    return MakeError(ErrorCode::Parse, where + ": not valid JSON: " + (at == std::string::npos ? msg : msg.substr(at)));
  }
}

}  // namespace sim
