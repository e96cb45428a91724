#include "assess/version.h"
namespace assess {
int DataFormatVersion() { return 1; }
}  // namespace assess
