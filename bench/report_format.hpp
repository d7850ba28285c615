// The report writers' shared parts (report_*.cpp and the studies' *_report.cpp): the rows' keys,
// which the JSON and the CSV share, and the text tables' formatting.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "report.hpp"
#include "timing.hpp"

namespace clshade::bench::report_detail {

using Json = nlohmann::ordered_json;

// Which optional key groups a run's rows carry. Every row of a run carries the same keys (null
// where they do not apply, as in the peer and roofline rows), so that every CSV line has the
// header's columns: the family keys in a --specialisation run, the culling keys with
// --cull-threshold or --culling, and the study's own keys with --culling.
struct KeyGroups {
  bool families = false;
  bool culling = false;
  bool study = false;
};
KeyGroups key_groups(const std::vector<Result>& results);

// The rows' keys in order, shared by the JSON and the CSV (report_json.cpp).
Json flat_row(const Result& r, const KeyGroups& keys);

std::string join(const std::vector<std::string>& v, const char* sep);

// Peers in the order they appear, the columns of the speed-up table and of the CSV.
std::vector<std::string> peer_names(const std::vector<Result>& results);

// Text (report_table.cpp): printf-style numbers, "-" for a missing or non-finite one.
std::string fmt(const char* f, double v);
std::string fmt_opt(const char* f, const std::optional<double>& v);
void pad(std::ostream& os, const std::string& s, std::size_t width, bool left = false);
// One table line without its newline: the columns padded to `widths`, space-separated, the
// first `left_columns` of them left-aligned.
void print_columns(std::ostream& os, const std::vector<std::string>& columns,
                   const std::vector<std::size_t>& widths, std::size_t left_columns);
// "median [min,max]" in milliseconds, with fewer digits for longer times.
std::string kernel_ms(const Summary& kernel);
// A table's first lines: the device, driver, CPU and command line of the header.
void print_machine(std::ostream& os, const Json& header);
void print_targets(std::ostream& os, const RunInfo& info);
void print_notes(std::ostream& os, const std::vector<Result>& results);

// Culled rows (culling_report.cpp), which the main table prints too with --cull-threshold: one
// line each against the unculled run of the same mode, and what the columns mean.
void print_cull_lines(std::ostream& os, const std::vector<const Result*>& rows, bool study);
void print_cull_legend(std::ostream& os);

}  // namespace clshade::bench::report_detail
