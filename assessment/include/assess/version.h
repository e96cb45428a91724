// Version of the trainee-data formats this build writes (scores, replays, reports).
#pragma once
namespace assess {
/// Schema version of the assessment data this build reads and writes.
int DataFormatVersion();
}  // namespace assess
