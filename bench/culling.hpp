// clshade-bench --culling: what light culling (ShadeOptions::cull_threshold) buys on the demo
// G-buffer with many lights, and what it costs in error (docs/PERFORMANCE.md, "Light culling").
#pragma once

#include <string>

#include "options.hpp"

namespace clshade::bench {

// Runs the target and the table in the one mode of `opt` and prints the tables, JSON or CSV on
// stdout; returns the exit code (1 when a row failed).
int run_culling(const Options& opt, const std::string& cmdline);

}  // namespace clshade::bench
