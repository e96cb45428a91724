#include "curricula/version.h"
namespace curricula {
int FileFormatVersion() { return 1; }
}  // namespace curricula
