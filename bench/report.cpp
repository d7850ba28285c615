// Ending a run (emit_run picks the writer: report_json.cpp, report_csv.cpp or the study's table),
// the culled rows' rates, and what the CSV and the tables share.
#include "report.hpp"

#include "machine.hpp"
#include "report_format.hpp"

namespace clshade::bench {
namespace report_detail {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::vector<std::string> peer_names(const std::vector<Result>& results) {
  std::vector<std::string> names;
  for (const Result& r : results)
    if (r.kind == "peer" && r.sample_lights_per_s) names.push_back(r.name);
  return names;
}

}  // namespace report_detail

void derive_cull_rates(Result& r, std::size_t samples, unsigned lights) {
  if (!r.cull) return;
  CullFigures& c = *r.cull;
  const double work = static_cast<double>(samples) * lights;
  auto rate = [&](const std::optional<Summary>& t) -> std::optional<double> {
    if (!t || t->median <= 0.0 || lights == 0) return std::nullopt;
    return work / t->median;
  };
  r.sample_lights_per_s = rate(r.end_to_end);
  c.kernel_sample_lights_per_s = rate(r.kernel);
  c.unculled_sample_lights_per_s = rate(c.unculled_end_to_end);
  c.unculled_kernel_sample_lights_per_s = rate(c.unculled_kernel);
  if (r.end_to_end && c.unculled_end_to_end && r.end_to_end->median > 0)
    c.speedup = c.unculled_end_to_end->median / r.end_to_end->median;
  if (r.kernel && c.unculled_kernel && r.kernel->median > 0)
    c.kernel_speedup = c.unculled_kernel->median / r.kernel->median;
  c.shaded_only_sample_lights_per_s = rate(c.shaded_only_end_to_end);
  if (r.end_to_end && c.shaded_only_end_to_end && r.end_to_end->median > 0)
    c.shaded_only_speedup = c.shaded_only_end_to_end->median / r.end_to_end->median;
  r.gflops_per_s.reset();
  r.percent_of_roofline.reset();
}

void emit_run(std::ostream& os, RunInfo& info, const std::vector<Result>& results, bool json,
              bool csv, double run_seconds, double load_start, TablePrinter table) {
  nlohmann::ordered_json& h = info.header;
  h["run_seconds"] = run_seconds;
  h["load_average_start"] = load_start;
  h["load_average_end"] = load_average();
  if (json) {
    os << to_json(info, results).dump(2) << "\n";
  } else if (csv) {
    print_csv(os, results);
  } else {
    table(os, info, results);
    os << "\nrun time " << run_seconds << " s\n";
  }
}

}  // namespace clshade::bench
