// The users CSV an admin imports (Store::ImportUsers): `name,role,cohort` rows, parsed and checked
// on their own here (no database); the store then checks what needs the database (names taken,
// cohorts that exist) and stores all rows or none.
#pragma once

#include <string>
#include <vector>

#include "assess/store.h"

namespace assess {

struct UserCsvRow {
  int line = 0;          ///< 1-based line in the file
  std::string name;
  Role role = Role::Trainee;
  std::string cohort;    ///< "" = none
};

/// Every row of `text`, or its problems (each with its line): a header line "name,role,cohort"
/// (any case) is skipped, blank lines too; fields are trimmed unless quoted ("" is a quote).
std::vector<UserCsvRow> ParseUsersCsv(const std::string& text, std::vector<UserImportProblem>* problems);

/// A random password of 14 letters and digits without look-alikes (0/O, 1/l/I): about 78 bits.
std::string MakeOneTimePassword();

}  // namespace assess
