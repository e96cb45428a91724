// Reading content files, private to sim: ReadContentFile (sim/json_reader.h) under the name the
// script loader uses, so every content file is refused the same way (missing, a directory,
// unreadable, too large).
#pragma once

#include <string>

#include "sim/json_reader.h"
#include "sim/status.h"

namespace sim {

/// The whole file as text, or the path and why it cannot be read.
inline Result<std::string> ReadTextFile(const std::string& path) { return ReadContentFile(path); }

}  // namespace sim
