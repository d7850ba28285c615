// The --culling tables (the target, then one line per light set, count and threshold), and the
// culled rows' lines, which the main table prints too with --cull-threshold.
#include <cmath>

#include "report.hpp"
#include "report_format.hpp"

namespace clshade::bench {

using report_detail::fmt;
using report_detail::fmt_opt;
using report_detail::Json;
using report_detail::pad;
using report_detail::print_columns;

namespace {

std::string ms(const std::optional<Summary>& s) {
  if (!s) return "-";
  const double v = s->median * 1e3;
  return fmt(v < 10 ? "%.2f" : v < 1000 ? "%.1f" : "%.0f", v);
}

// 1/256 rather than 0.00390625 for the powers of two the study uses.
std::string threshold_text(double t) {
  if (t == 0.0) return "0";
  int e = 0;
  if (std::frexp(t, &e) == 0.5 && e <= 0) return "1/" + fmt("%.0f", std::ldexp(1.0, 1 - e));
  return fmt("%.3g", t);
}

}  // namespace

namespace report_detail {

// One line per culled row: its rates against the unculled run of the same mode.
void print_cull_lines(std::ostream& os, const std::vector<const Result*>& rows, bool study) {
  const std::vector<std::size_t> w = {study ? 22u : 40u, 8, 8, 8, 9, 8, 8, 7, 9, 9, 9, 9, 9, 9, 6};
  const std::vector<std::string> head = {study ? "light set" : "name",
                                         "T",
                                         "G s-l/s",
                                         "unculled",
                                         "x uncull",
                                         "x kernel",
                                         "lights",
                                         "tiles",
                                         "bound",
                                         "cull ms",
                                         "ms",
                                         "uncull ms",
                                         "max diff",
                                         "/allow",
                                         "ok"};
  print_columns(os, head, w, 1);
  os << "\n";
  std::string last_group;
  for (const Result* r : rows) {
    const CullFigures& c = *r->cull;
    const std::string group = c.light_set + std::to_string(c.light_count) + c.part;
    if (study && !last_group.empty() && group != last_group) os << "\n";
    last_group = group;
    std::vector<std::string> col(head.size(), "-");
    col[0] = study ? c.light_set + " " + std::to_string(c.light_count) : r->name;
    col[1] = threshold_text(c.threshold);
    if (r->sample_lights_per_s) col[2] = fmt("%.3f", *r->sample_lights_per_s * 1e-9);
    if (c.unculled_sample_lights_per_s)
      col[3] = fmt("%.3f", *c.unculled_sample_lights_per_s * 1e-9);
    col[4] = fmt_opt("%.2fx", c.speedup);
    col[5] = fmt_opt("%.2fx", c.kernel_speedup);
    col[6] = fmt(c.mean_lights < 100 ? "%.1f" : "%.0f", c.mean_lights);
    col[7] = std::to_string(c.tiles);
    col[8] = fmt("%.2e", c.bound);
    col[9] = ms(c.cull_seconds);
    col[10] = ms(r->end_to_end);
    col[11] = ms(c.unculled_end_to_end);
    if (c.diff) {
      col[12] = fmt("%.2e", c.diff->max_abs_all);
      col[13] = fmt_opt("%.3f", c.diff->allowance_ratio);
      if (c.diff->allowance_ratio)
        col[14] = c.diff->over_allowance == 0 && c.diff->nonfinite == 0 ? "yes" : "NO";
    }
    print_columns(os, col, w, 1);
    os << "\n";
  }
}

void print_cull_legend(std::ostream& os) {
  os << "\n  G s-l/s: 10^9 x shaded samples x every light of the scene / median Shader::shade\n"
        "  time (tiling and light lists included), culled and unculled; x uncull: the ratio of\n"
        "  those times; x kernel: of the median kernel times; lights: ShadeStats::mean_lights;\n"
        "  bound: ShadeStats::cull_bound; cull ms: ShadeStats::cull_seconds (inside ms); max\n"
        "  diff: max |culled - unculled| over every channel; /allow: the largest of |culled -\n"
        "  unculled| / (T + the mode's bound, docs/NUMERICS.md), at most 1 when culling keeps\n"
        "  its promise (ok)\n";
}

}  // namespace report_detail

namespace {

void print_header(std::ostream& os, const Json& h) {
  os << "clshade-bench --culling\n";
  report_detail::print_machine(os, h);
  os << "  mode:      " << h["modes"][0].get<std::string>() << ", scene: the demo G-buffer with "
     << "scenes/default.json's materials, eye and ambient, generated lights\n";
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over each light set's unculled and culled runs\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs; the machine may be shared)\n";
}

// One part of the study ("target" or "table"): its image, its rows and, for the target, the
// unculled run on the shaded samples alone and the light-list build times.
void print_part(std::ostream& os, const Json& h, const char* part,
                const std::vector<Result>& results) {
  const Json& p = h[part];
  os << "\n" << part << ": " << p["description"].get<std::string>() << "\n";
  os << "  image " << p["image"].get<std::string>() << ", "
     << p["shaded_samples"].get<std::size_t>() << " shaded samples";
  if (p.contains("reached_lights_per_sample"))
    os << "; lights within range of a sample (distance test, every shaded sample): mean "
       << fmt("%.1f", p["reached_lights_per_sample"].get<double>()) << ", min "
       << p["reached_lights_min"].get<std::size_t>() << ", max "
       << p["reached_lights_max"].get<std::size_t>();
  os << "\n";
  std::vector<const Result*> rows;
  for (const Result& r : results) {
    if (!r.cull || r.cull->part != part) continue;
    if (!r.error.empty()) {
      os << "  " << r.name << " failed: " << r.error << "\n";
      continue;
    }
    rows.push_back(&r);
  }
  if (!rows.empty()) report_detail::print_cull_lines(os, rows, true);
  for (const Result* r : rows) {
    const CullFigures& c = *r->cull;
    if (!c.shaded_only_speedup || !c.shaded_only_sample_lights_per_s) continue;
    os << "  unculled on the shaded samples alone (background removed before the call): "
       << ms(c.shaded_only_end_to_end) << " ms, "
       << fmt("%.3f", *c.shaded_only_sample_lights_per_s * 1e-9)
       << " G s-l/s; culled T = " << threshold_text(c.threshold) << " is "
       << fmt("%.2fx", *c.shaded_only_speedup) << " that\n";
  }
  if (std::string(part) == "target" && h.contains("list_build")) {
    const Json& lb = h["list_build"];
    os << "  light lists at T = 0, " << lb["tiles"].get<std::size_t>() << " tiles: host "
       << fmt("%.1f", lb["host_ms_median"].get<double>()) << " ms ("
       << lb["host_entries"].get<std::size_t>() << " entries), flat device kernel "
       << fmt("%.1f", lb["device_ms_median"].get<double>()) << " ms ("
       << lb["device_entries"].get<std::size_t>() << " entries)\n";
  }
}

}  // namespace

void print_culling_table(std::ostream& os, const RunInfo& info,
                         const std::vector<Result>& results) {
  print_header(os, info.header);
  for (const char* part : {"target", "table"}) print_part(os, info.header, part, results);
  report_detail::print_cull_legend(os);
  report_detail::print_targets(os, info);
  report_detail::print_notes(os, results);
}

}  // namespace clshade::bench
