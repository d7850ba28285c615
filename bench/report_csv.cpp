// The CSV writer: one line per row with the JSON's keys as columns (nested objects as
// "key.subkey"), then a speed-up column per peer, the notes and the error.
#include <string>
#include <utility>
#include <vector>

#include "report.hpp"
#include "report_format.hpp"

namespace clshade::bench {

using report_detail::flat_row;
using report_detail::join;
using report_detail::Json;
using report_detail::key_groups;
using report_detail::KeyGroups;
using report_detail::peer_names;

namespace {

// A row's columns for the CSV: nested objects (the unculled figures) become "key.subkey".
std::vector<std::pair<std::string, Json>> csv_columns(const Json& row) {
  std::vector<std::pair<std::string, Json>> out;
  for (const auto& item : row.items()) {
    if (item.value().is_object()) {
      for (const auto& sub : item.value().items())
        out.emplace_back(item.key() + "." + sub.key(), sub.value());
    } else {
      out.emplace_back(item.key(), item.value());
    }
  }
  return out;
}

std::string csv_field(const Json& v) {
  if (v.is_null()) return "";
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

}  // namespace

void print_csv(std::ostream& os, const std::vector<Result>& results) {
  const std::vector<std::string> peers = peer_names(results);
  const KeyGroups keys = key_groups(results);
  std::vector<std::string> header;
  for (const auto& [key, value] : csv_columns(flat_row(Result{}, keys))) header.push_back(key);
  for (const auto& p : peers) header.push_back("speedup_vs:" + p);
  header.push_back("notes");
  header.push_back("error");
  for (std::size_t i = 0; i < header.size(); ++i) os << (i ? "," : "") << csv_field(header[i]);
  os << "\n";
  for (const Result& r : results) {
    bool first = true;
    for (const auto& [key, value] : csv_columns(flat_row(r, keys))) {
      os << (first ? "" : ",") << csv_field(value);
      first = false;
    }
    for (const auto& p : peers) {
      auto it = r.speedup_vs.find(p);
      os << "," << (it == r.speedup_vs.end() ? "" : csv_field(Json(it->second)));
    }
    os << "," << csv_field(Json(join(r.notes, "; "))) << "," << csv_field(Json(r.error)) << "\n";
  }
}

}  // namespace clshade::bench
