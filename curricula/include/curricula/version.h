// Version of the curriculum and exercise file format this build reads.
#pragma once
namespace curricula {
/// Format version of curriculum and exercise files.
int FileFormatVersion();
}  // namespace curricula
