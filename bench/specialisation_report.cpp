// The --specialisation table: one line per family, mode and kernel, the ceilings, then the
// Specialise::WhenReady figures.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

#include "report.hpp"
#include "report_format.hpp"

namespace clshade::bench {

using report_detail::fmt;
using report_detail::fmt_opt;
using report_detail::Json;
using report_detail::pad;
using report_detail::print_columns;

namespace {

void print_header(std::ostream& os, const Json& h) {
  os << "clshade-bench --specialisation\n";
  report_detail::print_machine(os, h);
  os << "  work:      " << h["samples"].get<std::size_t>()
     << " samples per frame, the same samples for every family\n";
  for (const Json& f : h["families"]) {
    os << "    " << std::left << std::setw(20) << f["name"].get<std::string>() << std::right << " "
       << f["description"].get<std::string>() << "\n";
  }
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over all rows; kernel = median OpenCL event time\n";
  os << "  builds:    cold = build_nonce build (+ the first dispatch's extra), disk = load from\n"
     << "             the on-disk cache into a fresh Context (+ first dispatch), memory = a\n"
     << "             Shader::prepare hitting the Context's programs\n";
  os << "  cache:     " << h["cache_dir"].get<std::string>() << " (this run only)\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs; the machine may be shared)\n\n";
}

std::string frames(const std::optional<double>& v) {
  if (!v) return "-";
  if (std::isinf(*v)) return "never";
  return fmt(*v < 10 ? "%.1f" : "%.0f", *v);
}

// The row's columns after family/scene, mode and kernel.
void fill_measured(std::vector<std::string>& c, const Result& r) {
  if (r.sample_lights_per_s) c[3] = fmt("%.3f", *r.sample_lights_per_s * 1e-9);
  c[4] = fmt_opt("%.1f", r.gbytes_per_s);
  c[5] = fmt_opt("%.0f", r.percent_of_roofline);
  if (r.kernel) c[6] = report_detail::kernel_ms(*r.kernel);
  c[7] = r.speedup_vs_generic ? fmt("%.2fx", *r.speedup_vs_generic) : "-";
  if (r.build_seconds_cold)
    c[8] = fmt("%.2f", *r.build_seconds_cold) + " (+" +
           fmt_opt("%.2f", r.first_dispatch_seconds_cold) + ")";
  if (r.build_seconds_warm_disk)
    c[9] =
        fmt("%.1f", *r.build_seconds_warm_disk * 1e3) + " (+" +
        (r.first_dispatch_seconds_warm_disk ? fmt("%.1f", *r.first_dispatch_seconds_warm_disk * 1e3)
                                            : std::string("-")) +
        ")";
  if (r.build_seconds_warm_memory) c[10] = fmt("%.1f", *r.build_seconds_warm_memory * 1e6);
  if (r.break_even_frames)
    c[11] = frames(r.break_even_frames) + " / " + frames(r.break_even_frames_warm_disk);
  if (r.accuracy) {
    c[12] = fmt("%.2e", r.accuracy->max_rel);
    c[13] = std::to_string(r.accuracy->nonfinite);
  }
}

// The family rows, a blank line between families; returns the ceilings, printed after them.
std::vector<const Result*> print_rows(std::ostream& os, const std::vector<Result>& results) {
  const std::vector<std::size_t> w = {20, 12, 11, 8, 6, 6, 23, 9, 13, 14, 7, 15, 9, 6};
  const std::vector<std::string> head = {"family/scene",
                                         "mode",
                                         "kernel",
                                         "G s-l/s",
                                         "GB/s",
                                         "%roof",
                                         "kernel ms med [min,max]",
                                         "x generic",
                                         "cold s (+1st)",
                                         "disk ms (+1st)",
                                         "mem us",
                                         "break-even c/d",
                                         "max rel",
                                         "nonfin"};
  print_columns(os, head, w, 3);
  os << "\n";
  std::string last_family;
  std::vector<const Result*> ceilings;
  for (const Result& r : results) {
    if (r.kind == "roofline") {
      ceilings.push_back(&r);
      continue;
    }
    if (r.family != last_family && !last_family.empty()) os << "\n";
    last_family = r.family;
    std::vector<std::string> c(head.size(), "-");
    c[0] = r.scene;
    c[1] = r.precision;
    c[2] = r.specialised ? (*r.specialised ? "specialised" : "generic") : "-";
    if (!r.error.empty()) {
      print_columns(os, std::vector<std::string>(c.begin(), c.begin() + 3), w, 3);
      os << " failed: " << r.error << "\n";
      continue;
    }
    fill_measured(c, r);
    print_columns(os, c, w, 3);
    os << "\n";
  }
  return ceilings;
}

void print_ceilings(std::ostream& os, const std::vector<const Result*>& ceilings) {
  if (ceilings.empty()) return;
  os << "\nceilings, measured in the same rounds (%roof is against these):\n";
  for (const Result* r : ceilings) {
    os << "  ";
    pad(os, r->name, 44, true);
    if (!r->error.empty())
      os << " failed: " << r->error;
    else if (r->gflops_per_s)
      os << " " << fmt("%.1f", *r->gflops_per_s) << " GFLOP/s";
    else if (r->gbytes_per_s)
      os << " " << fmt("%.2f", *r->gbytes_per_s) << " GB/s";
    os << "\n";
  }
}

// Specialise::WhenReady: the specialised rows' tiering figures.
void print_tiering(std::ostream& os, const std::vector<Result>& results) {
  bool any_tiering = false;
  for (const Result& r : results) any_tiering |= r.tiering.has_value();
  if (!any_tiering) return;
  os << "\nwhen ready (generic kernel until the specialised one is built in the background):\n";
  const std::vector<std::string> th = {
      "scene",      "mode",       "first call ms", "to spec. s", "generic frames",
      "generic ms", "spec. ms",   "slowest x",     "vs idle",    "vs after",
      "swap ms",    "break-even", "b-e idle"};
  const std::vector<std::size_t> tw = {20, 8, 13, 10, 14, 10, 9, 9, 11, 15, 8, 10, 9};
  print_columns(os, th, tw, 2);
  os << "\n";
  for (const Result& r : results) {
    if (!r.tiering) continue;
    const Result::Tiering& t = *r.tiering;
    const std::vector<std::string> c = {
        r.scene,
        r.precision,
        fmt("%.1f", t.first_result_seconds * 1e3),
        fmt("%.2f", t.seconds_to_specialised),
        std::to_string(t.generic_frames),
        t.generic_frame_seconds ? fmt("%.1f", *t.generic_frame_seconds * 1e3) : "-",
        fmt("%.1f", t.specialised_frame_seconds * 1e3),
        t.slowest_frame_ratio > 0 ? fmt("%.2f", t.slowest_frame_ratio) : "-",
        t.median_frame_vs_generic_row ? fmt("%.2f", *t.median_frame_vs_generic_row) + "/" +
                                            fmt("%.2f", *t.slowest_frame_vs_generic_row)
                                      : "-",
        t.median_frame_vs_idle
            ? fmt("%.2f", *t.median_frame_vs_idle) + "/" + fmt("%.2f", *t.slowest_frame_vs_idle) +
                  " (" + fmt("%.2f", *t.idle_slowest_ratio) + ")"
            : "-",
        fmt("%.1f", t.swap_frame_seconds * 1e3),
        frames(t.break_even_frames),
        frames(t.break_even_frames_vs_idle)};
    print_columns(os, c, tw, 2);
    os << "\n";
  }
  os << "  first call: a 1024-sample call on a fresh Context, generic programs cached; frames:\n"
        "  the row's samples back to back, wall time; slowest x: the slowest generic frame\n"
        "  after the first over their median; vs idle: the median/slowest of those frames\n"
        "  over the generic row's median frame, shaded with no build running; vs after: the\n"
        "  same over the median of 30 generic frames shaded right after the specialised\n"
        "  ones, no build running (in brackets: their own slowest over their median);\n"
        "  break-even: frames until the saving pays for the swap frame's extra time and the\n"
        "  generic frames' slowdown, both against the median frame beside the build; b-e\n"
        "  idle: the same against the idle generic frame (vs after), which counts what the\n"
        "  build took from every frame\n";
}

// The driver's cost for a one-line program, and the break-evens that it alone gives.
void print_driver_floor(std::ostream& os, const Json& h, const std::vector<Result>& results) {
  const int programs = h.value("driver_floor_programs", 0);
  if (programs == 0) return;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const Result& r : results) {
    if (!r.break_even_frames_floor || std::isinf(*r.break_even_frames_floor)) continue;
    lo = std::min(lo, *r.break_even_frames_floor);
    hi = std::max(hi, *r.break_even_frames_floor);
  }
  os << "  driver floor: a one-line program costs "
     << fmt("%.0f", 1e3 * h["driver_floor_build_seconds"].get<double>()) << " ms to build and "
     << fmt("%.0f", 1e3 * h["driver_floor_first_launch_seconds"].get<double>())
     << " ms at its\n  first launch (medians of " << programs << ", each new to every cache)";
  if (hi > 0)
    os << "; that alone, against the\n  specialised kernels' savings, is a break-even of "
       << frames(lo) << " to " << frames(hi) << " frames";
  os << "\n";
}

}  // namespace

void print_specialisation_table(std::ostream& os, const RunInfo& info,
                                const std::vector<Result>& results) {
  print_header(os, info.header);
  print_ceilings(os, print_rows(os, results));
  os << "\n  x generic: kernel-time ratio, generic / specialised, on the same scene;\n"
        "  break-even c/d: frames until the specialised kernel's saving pays for its cold\n"
        "  build (c) or its disk load (d), first dispatch included, when a call waits for it\n";
  print_driver_floor(os, info.header, results);
  print_tiering(os, results);
  const Json& started = info.header.value("builder_start_seconds", Json(nullptr));
  if (started.is_number())
    os << "  the background builder was started with the run's Context "
          "(Context::start_background_builder) and was ready after "
       << fmt("%.2f", started.get<double>()) << " s, before the families\n";
  else if (!info.header.value("builder_started_ahead", true))
    os << "  the background builder started at the first build that needed it"
          " (--cold-builder, or no helper to start)\n";
  report_detail::print_targets(os, info);
  report_detail::print_notes(os, results);
}

}  // namespace clshade::bench
