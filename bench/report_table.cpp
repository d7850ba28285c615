// The main run's text table, and the text helpers every table shares (report_format.hpp).
#include <cmath>
#include <cstdio>
#include <iomanip>

#include "report.hpp"
#include "report_format.hpp"

namespace clshade::bench {

using report_detail::fmt;
using report_detail::fmt_opt;
using report_detail::Json;
using report_detail::kernel_ms;
using report_detail::pad;
using report_detail::peer_names;
using report_detail::print_columns;

namespace report_detail {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string fmt_opt(const char* f, const std::optional<double>& v) {
  return v && std::isfinite(*v) ? fmt(f, *v) : "-";
}

void pad(std::ostream& os, const std::string& s, std::size_t width, bool left) {
  if (left) os << std::left;
  os << std::setw(static_cast<int>(width)) << s << std::right;
}

void print_columns(std::ostream& os, const std::vector<std::string>& columns,
                   const std::vector<std::size_t>& widths, std::size_t left_columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) os << ' ';
    pad(os, columns[i], widths[i], i < left_columns);
  }
}

std::string kernel_ms(const Summary& kernel) {
  const int digits = kernel.median < 0.01 ? 2 : kernel.median < 1 ? 1 : 0;
  const std::string f = "%." + std::to_string(digits) + "f";
  return fmt(f.c_str(), kernel.median * 1e3) + " [" + fmt(f.c_str(), kernel.min * 1e3) + "," +
         fmt(f.c_str(), kernel.max * 1e3) + "]";
}

void print_machine(std::ostream& os, const Json& h) {
  os << "  device:    " << h["device"]["description"].get<std::string>() << "\n";
  os << "  driver:    " << h["driver"].get<std::string>() << "\n";
  os << "  cpu:       " << h["cpu_model"].get<std::string>() << "\n";
  os << "  command:   " << h["command_line"].get<std::string>() << "\n";
}

void print_targets(std::ostream& os, const RunInfo& info) {
  if (info.targets.empty()) return;
  os << "\ntargets:\n";
  for (const Target& t : info.targets) {
    const std::string verdict = !t.met ? "not measured" : *t.met ? "met" : "NOT MET";
    os << "  " << std::left << std::setw(74) << t.description << std::right << " " << std::setw(10)
       << fmt_opt("%.3g", t.value) << " " << t.unit << "  " << verdict << "\n";
  }
}

void print_notes(std::ostream& os, const std::vector<Result>& results) {
  bool any_note = false;
  for (const Result& r : results) {
    if (r.notes.empty()) continue;
    if (!any_note) os << "\nnotes:\n";
    any_note = true;
    os << "  " << r.name << ": " << join(r.notes, "; ") << "\n";
  }
}

}  // namespace report_detail

namespace {

void print_header(std::ostream& os, const Json& h) {
  os << "clshade-bench\n";
  report_detail::print_machine(os, h);
  os << "  work:      " << h["samples"].get<std::size_t>() << " samples x "
     << h["light_count"].get<unsigned>() << " lights (" << h["light_mix"].get<std::string>()
     << "), " << h["specular_model"].get<std::string>() << ", shininess "
     << h["shininess"].get<double>() << "\n";
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over all rows; median [min, max];\n"
     << "             kernel = OpenCL event time (host peers: wall time)\n";
  os << "  flops:     " << fmt("%.1f", h["flops_per_sample_light"].get<double>())
     << " per sample-light + " << fmt("%.0f", h["flops_per_sample"].get<double>())
     << " per sample (see --help)\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs)\n";
  os << "  reference: double, " << h["reference_threads"].get<int>() << " threads, "
     << fmt("%.2f", h["reference_seconds"].get<double>()) << " s for the full set\n\n";
}

// One line per row: rates, times, build times and accuracy.
void print_rows(std::ostream& os, const std::vector<Result>& results) {
  const std::vector<std::size_t> w = {40, 8, 7, 8, 6, 24, 9, 12, 9, 9, 9, 5, 6};
  const std::vector<std::string> head = {
      "name",   "G s-l/s",     "GB/s",    "GFLOP/s", "%roof",     "kernel ms med [min,max]",
      "e2e ms", "build c/w s", "max abs", "max rel", "p99.9 abs", "8bit",
      "nonfin"};
  print_columns(os, head, w, 1);
  os << "\n";
  for (const Result& r : results) {
    std::vector<std::string> c(head.size(), "-");
    c[0] = r.name;
    if (!r.error.empty()) {
      pad(os, r.name, w[0], true);
      os << " failed: " << r.error << "\n";
      continue;
    }
    if (r.sample_lights_per_s) c[1] = fmt("%.3f", *r.sample_lights_per_s * 1e-9);
    c[2] = fmt_opt("%.1f", r.gbytes_per_s);
    c[3] = fmt_opt("%.1f", r.gflops_per_s);
    c[4] = fmt_opt("%.1f", r.percent_of_roofline);
    if (r.kernel) c[5] = kernel_ms(*r.kernel);
    if (r.end_to_end) c[6] = fmt("%.1f", r.end_to_end->median * 1e3);
    if (r.build_seconds_cold)
      c[7] = fmt("%.2f", *r.build_seconds_cold) + "/" + fmt_opt("%.2f", r.build_seconds_warm);
    if (r.accuracy) {
      c[8] = fmt("%.2e", r.accuracy->max_abs);
      c[9] = fmt("%.2e", r.accuracy->max_rel);
      c[10] = fmt("%.2e", r.accuracy->p999_abs);
      c[11] = std::to_string(r.accuracy->max_8bit_diff);
      c[12] = std::to_string(r.accuracy->nonfinite);
    }
    print_columns(os, c, w, 1);
    os << "\n";
  }
}

// Each measured row's speed-up over each peer.
void print_speedups(std::ostream& os, const std::vector<Result>& results) {
  const std::vector<std::string> peers = peer_names(results);
  if (peers.empty()) return;
  os << "\nspeed-up (sample-lights/s ratio) over each peer:\n";
  for (std::size_t p = 0; p < peers.size(); ++p) os << "  [" << p + 1 << "] " << peers[p] << "\n";
  pad(os, "", 40);
  for (std::size_t p = 0; p < peers.size(); ++p) pad(os, "[" + std::to_string(p + 1) + "]", 10);
  os << "\n";
  for (const Result& r : results) {
    if (r.kind == "roofline" || !r.sample_lights_per_s) continue;
    pad(os, r.name, 40, true);
    for (const auto& p : peers) {
      auto it = r.speedup_vs.find(p);
      pad(os, it == r.speedup_vs.end() ? "-" : fmt("%.2fx", it->second), 10);
    }
    os << "\n";
  }
}

// With --cull-threshold: the culled rows against their unculled runs.
void print_culled(std::ostream& os, const std::vector<Result>& results) {
  std::vector<const Result*> culled;
  for (const Result& r : results)
    if (r.cull && r.error.empty()) culled.push_back(&r);
  if (culled.empty()) return;
  os << "\nculled at T = " << culled.front()->cull->threshold
     << " against unculled, in the same rounds (the culled rows' G s-l/s, here and above,\n"
        "are whole Shader::shade calls; GB/s above is kernel time; the peers are unculled):\n";
  report_detail::print_cull_lines(os, culled, false);
  report_detail::print_cull_legend(os);
}

}  // namespace

void print_table(std::ostream& os, const RunInfo& info, const std::vector<Result>& results) {
  print_header(os, info.header);
  print_rows(os, results);
  print_speedups(os, results);
  print_culled(os, results);
  report_detail::print_targets(os, info);
  report_detail::print_notes(os, results);
}

}  // namespace clshade::bench
