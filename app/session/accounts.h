// What the users screen and `irsim user import` / `irsim demo-db --passwords` share: a users CSV
// imported from its file, and the one-time passwords written for the admin alone (mode 0600, a
// new file, written inside the store's transaction so no user is stored whose password is lost).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "assess/store.h"

namespace app {

/// Where an import writes the one-time passwords by default: the CSV's path + ".passwords".
std::string DefaultPasswordsPath(const std::string& csv_path);

/// Creates `path` readable and writable only by its owner (0600; refused if it exists, so no
/// one else's file or link is written through) with `text`, flushed to disk.
sim::Status WritePrivateFile(const std::string& path, const std::string& text);

/// The passwords file: a comment saying what it is, then "name<TAB>password" a line.
std::string OneTimePasswordsText(const std::vector<assess::OneTimePassword>& users, const std::string& what);

/// Sets the filter's dates from "YYYY-MM-DD" texts ("" = no bound; the "to" day is included),
/// or says which does not parse (the audit screen and `irsim audit`).
sim::Status SetAuditDates(const std::string& from, const std::string& to, assess::AuditFilter* filter);

/// Reads `csv_path` and imports it (Store::ImportUsers); the one-time passwords go to
/// `passwords_path` ("" = DefaultPasswordsPath) inside the import's transaction. A refused file
/// (bad rows: UserImport::problems), a cancel, or a file that cannot be written stores nothing.
sim::Result<assess::UserImport> ImportUsersFile(assess::Store& store, const assess::Actor& admin, const std::string& csv_path,
                                                std::string passwords_path, bool create_cohorts,
                                                std::function<bool(int, int)> progress = {});

}  // namespace app
