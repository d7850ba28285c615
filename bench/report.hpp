// What the bench measured, and how it is printed: a table for people, JSON and CSV for tools.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "accuracy.hpp"
#include "cull_compare.hpp"
#include "timing.hpp"

namespace clshade::bench {

// A culled measurement (--cull-threshold, --culling) and the unculled one of the same mode,
// measured in the same rounds. Culled rates are for whole Shader::shade calls (tiling and light
// lists included): samples x every light of the scene / median ShadeStats::total_seconds; the
// kernel_ rates use the median kernel time instead.
struct CullFigures {
  double threshold = 0.0;
  std::size_t tiles = 0;                // ShadeStats::tiles
  double mean_lights = 0.0;             // ShadeStats::mean_lights
  double bound = 0.0;                   // ShadeStats::cull_bound
  std::optional<Summary> cull_seconds;  // ShadeStats::cull_seconds
  std::optional<double> kernel_sample_lights_per_s;
  std::optional<Summary> unculled_kernel, unculled_end_to_end;
  double unculled_mean_lights = 0.0;
  std::optional<double> unculled_sample_lights_per_s, unculled_kernel_sample_lights_per_s;
  std::optional<double> speedup;         // unculled / culled median total seconds
  std::optional<double> kernel_speedup;  // the same with kernel seconds
  std::optional<CullDiff> diff;          // last run's outputs, culled against unculled

  // --culling only.
  std::string part;       // "target" or "table"
  std::string light_set;  // "ranged" or "unranged"
  unsigned light_count = 0;
  std::string image;                                // "WxH"
  std::optional<double> reached_lights_per_sample;  // the distance test, ranged sets only
  // The target only: the unculled run on the shaded samples alone (background removed before
  // the call), which the unculled kernel otherwise shades and then masks.
  std::optional<Summary> shaded_only_kernel, shaded_only_end_to_end;
  std::optional<double> shaded_only_sample_lights_per_s, shaded_only_speedup;
};

// One row: a clshade mode, a peer or a roofline micro-kernel. Optional fields are null in the
// JSON where they do not apply.
struct Result {
  std::string name;
  std::string kind;       // "clshade", "peer" or "roofline"
  std::string precision;  // clshade's mode name, or "float" / "double" for peers and rooflines
  std::string shape;      // clshade's kernel shape, "" elsewhere
  unsigned vector_width = 0;
  bool double_math = false;  // bounded by the fp64 FMA ceiling rather than the fp32 one

  std::size_t samples_timed = 0;  // samples each timed run shaded
  // Times are reported for the full sample count: measured seconds times this factor (> 1 for
  // peers timed on a subset).
  double time_scale = 1.0;
  std::optional<Summary> kernel;      // seconds
  std::optional<Summary> end_to_end;  // seconds
  std::optional<double> build_seconds_cold, build_seconds_warm;

  double bytes_per_sample = 0.0;
  std::optional<double> sample_lights_per_s, gbytes_per_s, gflops_per_s, percent_of_roofline;

  std::optional<Accuracy> accuracy;
  std::size_t accuracy_samples = 0;
  std::map<std::string, double> speedup_vs;

  // --specialisation only (its JSON and CSV rows all carry these keys, null where they do not
  // apply): one scene family's specialised or generic kernel. Build times are the library's
  // ShadeStats::build_seconds (cold: a build_nonce build; warm disk: the load into a fresh Context;
  // warm memory: the wall time of a Shader::prepare that hits the Context's programs);
  // first_dispatch_seconds_* is what the first dispatch costs beyond the second, where the driver
  // compiles per local size.
  std::string family;
  std::string scene;
  std::optional<double> shininess;
  std::optional<bool> specialised;
  std::optional<double> build_seconds_warm_disk, build_seconds_warm_disk_max;
  std::optional<double> build_seconds_warm_memory;
  std::optional<double> first_dispatch_seconds_cold, first_dispatch_seconds_warm_disk;
  // build_seconds_cold's two steps: the build from source (clBuildProgram) and the driver's
  // compile at the first launch, which Shader::prepare does (PrepareStats).
  std::optional<double> build_seconds_cold_compile, build_seconds_cold_first_launch;
  // Frames (of this row's sample count) after which the kernel-time saving over the generic
  // kernel has paid for the cold build or the disk load, first dispatch included; +infinity
  // ("never" in the JSON) when the specialised kernel is not faster.
  std::optional<double> break_even_frames, break_even_frames_warm_disk;
  // The same saving against the driver's own cost for a one-line program (DriverFloor): the
  // break-even that no specialised program, however small, can beat on this driver.
  std::optional<double> break_even_frames_floor;
  std::optional<double> speedup_vs_generic;
  // Specialise::WhenReady on a fresh Context with the generic programs cached and the scene's
  // specialised program new: the first call's wall time (a 1024-sample probe), the time from it
  // to the end of the first frame the specialised kernel shaded, the frames shaded meanwhile
  // with the generic kernel, each kind's median frame (wall time, this row's samples), the
  // slowest generic frame after the first over their median, the swap frame's wall time, and
  // the frames until the saving pays for what the switch cost the frames (the swap frame's
  // extra and the generic frames' slowdown while the build ran): specialised rows only.
  struct Tiering {
    double first_result_seconds = 0, seconds_to_specialised = 0;
    std::size_t generic_frames = 0;
    std::optional<double> generic_frame_seconds;
    double specialised_frame_seconds = 0, slowest_frame_ratio = 0, swap_frame_seconds = 0;
    std::optional<double> break_even_frames;
    // The median and the slowest generic frame while the build ran (after the first), over the
    // generic row's median end-to-end frame (same samples, no build running): what the build
    // costs the frames, where slowest_frame_ratio compares frames that all shared the machine
    // with it.
    std::optional<double> median_frame_vs_generic_row, slowest_frame_vs_generic_row;
    // The same comparison against generic frames shaded right after the specialised ones
    // (Specialise::Never, no build running), in the same loop: on a shared machine whose speed
    // drifts over seconds, the row measured earlier in the run is a poor yardstick.
    // idle_slowest_ratio is those frames' own slowest over their median: the spread that a
    // frame shows with no build at all.
    std::size_t idle_frames = 0;
    std::optional<double> idle_frame_seconds, idle_slowest_ratio;
    std::optional<double> median_frame_vs_idle, slowest_frame_vs_idle;
    // break_even_frames with the idle generic frame as the yardstick of both sides: the cost is
    // every generic frame's excess over it while the build ran (what the build took from the
    // frames) and the swap frame's extra, the saving is the idle generic frame less a
    // specialised one. break_even_frames measures both against the frames beside the build,
    // which the build itself slows, so it counts neither that slowdown as a cost nor leaves it
    // out of the saving.
    std::optional<double> break_even_frames_vs_idle;
    std::string builder;  // CLSHADE_BUILDER: "process", "thread" or "wait"
  };
  std::optional<Tiering> tiering;

  std::optional<CullFigures> cull;

  std::vector<std::string> notes;
  std::string error;  // non-empty: this row could not be measured

  // Not reported: a hash of the outputs, to tell whether two modes computed the same bits.
  std::uint64_t output_hash = 0;
  // Not reported: the median time the library itself took inside the row's calls
  // (ShadeStats::total_seconds), where the row times a wrapper around it (the Python API).
  std::optional<double> library_seconds;
};

struct Target {
  std::string name;
  std::string description;
  std::optional<double> value;
  double threshold = 0.0;
  std::string unit;
  std::optional<bool> met;        // null: not measured in this run
  std::string comparison = ">=";  // how value meets threshold: ">=", "<", ...
};

// Everything the JSON says besides the results.
struct RunInfo {
  nlohmann::ordered_json header;  // machine, device, command line, parameters, formulas
  std::vector<Target> targets;
};

// The writers, one per format (report_json.cpp, report_csv.cpp), and the tables, each beside
// its run (report_table.cpp, specialisation_report.cpp, culling_report.cpp).
nlohmann::ordered_json to_json(const RunInfo& info, const std::vector<Result>& results);
void print_csv(std::ostream& os, const std::vector<Result>& results);
void print_table(std::ostream& os, const RunInfo& info, const std::vector<Result>& results);
// The --specialisation table: one line per family, mode and kernel, then the tiering figures.
void print_specialisation_table(std::ostream& os, const RunInfo& info,
                                const std::vector<Result>& results);
// The --culling tables: the target, then one line per light set, count and threshold.
void print_culling_table(std::ostream& os, const RunInfo& info, const std::vector<Result>& results);

// Ends a run: records its time and the load at its end in the header, then writes it to `os`
// as JSON, as CSV, or as `table` followed by the run time.
using TablePrinter = void (*)(std::ostream&, const RunInfo&, const std::vector<Result>&);
void emit_run(std::ostream& os, RunInfo& info, const std::vector<Result>& results, bool json,
              bool csv, double run_seconds, double load_start, TablePrinter table);

// With --cull-threshold and --culling: moves a culled row's rates to whole-call time (the
// kernel-time rates go to cull->kernel_*), fills the unculled rates and the speed-ups, and
// drops GFLOP/s and % of roofline, whose nominal flops count lights that were not evaluated.
// `samples` are those shaded, `lights` every light of the scene. Call after derive_rates.
void derive_cull_rates(Result& r, std::size_t samples, unsigned lights);

}  // namespace clshade::bench
