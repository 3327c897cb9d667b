#include "client/output.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <iostream>

namespace adh::client {
using nlohmann::json;

std::string fmt_num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.dump();
  if (v.is_number()) return fmt_num(v.get<double>());
  return v.dump();
}

std::string cell_at(const json& obj, const char* pointer) {
  const json::json_pointer p(pointer);
  if (!obj.is_object() || !obj.contains(p)) return "";
  return cell(obj.at(p));
}

namespace {
bool looks_numeric(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}
std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
void flatten(const json& v, const std::string& prefix, Table& t) {
  if (v.is_object() && !v.empty()) {
    for (auto it = v.begin(); it != v.end(); ++it) flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), t);
  } else if (v.is_array() && !v.empty() && v.size() <= 8 && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_primitive(); })) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + cell(x);
    t.rows.push_back({prefix, s});
  } else if (v.is_array() && !v.empty()) {
    if (std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_string(); })) {
      for (std::size_t i = 0; i < v.size(); ++i) t.rows.push_back({prefix + "[" + std::to_string(i) + "]", cell(v[i])});
    } else {
      t.rows.push_back({prefix, "(" + std::to_string(v.size()) + " items; see --json)"});
    }
  } else {
    t.rows.push_back({prefix, cell(v)});
  }
}
}  // namespace

void print_csv(const Table& t) {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + csv_quote(cells[i]);
    std::cout << s << '\n';
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
}

void print_table(const Table& t, Format f) {
  if (f == Format::csv) return print_csv(t);
  const std::size_t n = t.header.size();
  std::vector<std::size_t> w(n, 0);
  std::vector<bool> numeric(n, true);
  for (std::size_t i = 0; i < n; ++i) w[i] = t.header[i].size();
  for (const auto& r : t.rows)
    for (std::size_t i = 0; i < n && i < r.size(); ++i) {
      w[i] = std::max(w[i], r[i].size());
      if (!r[i].empty() && !looks_numeric(r[i])) numeric[i] = false;
    }
  auto line = [&](const std::vector<std::string>& cells, bool head) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
      std::string c = i < cells.size() ? cells[i] : "";
      if (head) c = upper(c);
      const std::string pad(w[i] - std::min(w[i], c.size()), ' ');
      const bool last = i + 1 == n;
      if (numeric[i] && !head) s += pad + c;
      else s += c + (last ? "" : pad);
      if (!last) s += "  ";
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    std::cout << s << '\n';
  };
  line(t.header, true);
  for (const auto& r : t.rows) line(r, false);
  if (t.rows.empty()) note("(no rows)");
}

Table fields_table(const json& obj) {
  Table t{{"field", "value"}, {}};
  flatten(obj, "", t);
  return t;
}

void print_fields(const json& obj, Format f) {
  if (f == Format::json) return print_json(obj);
  Table t = fields_table(obj);
  if (f == Format::csv) {  // one row, one column per field
    Table wide;
    for (const auto& r : t.rows) wide.header.push_back(r[0]);
    wide.rows.emplace_back();
    for (const auto& r : t.rows) wide.rows.back().push_back(r[1]);
    return print_csv(wide);
  }
  std::size_t w = 0;
  for (const auto& r : t.rows) w = std::max(w, r[0].size());
  for (const auto& r : t.rows) std::cout << r[0] << ':' << std::string(w - r[0].size() + 2, ' ') << r[1] << '\n';
}

void print_json(const json& j) { std::cout << j.dump(2) << '\n'; }

void note(const std::string& msg) { std::cerr << msg << '\n'; }

void note_if_cut(bool more, const std::string& what, int limit) {
  if (more) note("more " + what + " than --limit " + std::to_string(limit) + "; raise --limit to see them");
}

}  // namespace adh::client
