#pragma once
// Data goes to stdout (a table for people, --json and --csv for scripts); messages go to stderr.
#include "client/context.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace adh::client {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// A cell for a JSON value: "" for null, %.4g for doubles, integers and strings as they are.
std::string cell(const nlohmann::json& v);
std::string cell_at(const nlohmann::json& obj, const char* pointer);  // "" if absent
std::string fmt_num(double v, int digits = 4);

// Table: aligned columns with an upper-case header (numbers right-aligned). CSV: RFC 4180 quoting.
void print_table(const Table& t, Format f);
void print_csv(const Table& t);
// A single object as FIELD VALUE lines (nested objects flattened with dots).
void print_fields(const nlohmann::json& obj, Format f);
Table fields_table(const nlohmann::json& obj);
void print_json(const nlohmann::json& j);

// Messages for people, on stderr.
void note(const std::string& msg);
// After a listing that --limit cut short (`more`): says so, naming what was listed.
void note_if_cut(bool more, const std::string& what, int limit);

}  // namespace adh::client
