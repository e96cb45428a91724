#include "content.h"

namespace simtest {
std::string ContentDir() { return IRSIM_CONTENT_DIR; }
}  // namespace simtest
