#pragma once
// Reading a daemon's ledger behind its back, read-only, the way an admin with sqlite3 would.
#include <filesystem>
#include <string>

namespace adh::test {

// The first column of every row `sql` gives, one per line ("NULL" for a null); SQLite's error
// message if the statement fails, "open failed" if the file does not open.
std::string sql_one(const std::filesystem::path& db, const std::string& sql);

}  // namespace adh::test
