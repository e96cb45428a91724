// The SQLite backend of sql::Db (sql.h): a file opened with sqlite3_open_v2.
#pragma once

#include "sql.h"

namespace assess::sql {

/// Opens `path` (flags: SQLite's open flags); on failure the message names the path.
sim::Result<std::unique_ptr<Db>> OpenSqlite(const std::string& path, int flags, int busy_timeout_ms, int64_t max_bytes);
/// SQLite's flags for read-write, and read-write-create.
int SqliteOpenFlags(bool create);

}  // namespace assess::sql
