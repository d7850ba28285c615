#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <system_error>
#include <utility>

#include "cli.hpp"
#include "clshade/errors.hpp"

namespace clshade::cli {

Args::Args(const std::vector<std::string>& argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags) {
  auto known = [](const std::vector<std::string>& list, const std::string& s) {
    return std::find(list.begin(), list.end(), s) != list.end();
  };
  for (std::size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    std::string name = a.substr(2), value;
    auto eq = name.find('=');
    bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    // A repeated option is a mistake in the command line, not a choice between its values.
    if (values_.count(name) != 0 && (known(flags, name) || known(valued, name)))
      throw UsageError("--" + name + " is given twice");
    if (known(flags, name)) {
      if (inline_value) throw UsageError("--" + name + " takes no value");
      values_[name] = "1";
    } else if (known(valued, name)) {
      if (!inline_value) {
        if (i + 1 >= argv.size()) throw UsageError("--" + name + " needs a value");
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
}

bool Args::has(const std::string& name) const { return values_.count(name) != 0; }

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::string Args::require(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("--" + name + " is required");
  return it->second;
}

int Args::get_int(const std::string& name, int fallback, int min, int max) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  long v = std::strtol(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0' || v < min || v > max) {
    throw UsageError("--" + name + " must be an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got '" + it->second + "'");
  }
  return static_cast<int>(v);
}

ShadeOptions shade_options(const Args& args) {
  ShadeOptions o;
  // World-space G-buffers far from the origin keep their precision (docs/NUMERICS.md).
  o.origin_mode = OriginMode::Auto;
  try {
    if (args.has("precision")) o.precision = parse_precision(args.get("precision"));
    if (args.has("shape")) o.shape = parse_kernel_shape(args.get("shape"));
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  if (args.has("nonfinite")) {
    const std::string v = args.get("nonfinite");
    if (v == "reject") {
      o.nonfinite = NonFinitePolicy::Reject;
    } else if (v == "zero") {
      o.nonfinite = NonFinitePolicy::ShadeAsZero;
    } else {
      throw UsageError("--nonfinite must be reject or zero, got '" + v + "'");
    }
  }
  if (args.has("cull-threshold")) {
    const std::string v = args.get("cull-threshold");
    char* end = nullptr;
    const double t = std::strtod(v.c_str(), &end);
    // !(t >= 0) also catches NaN.
    if (v.empty() || *end != '\0' || !std::isfinite(t) || !(t >= 0.0)) {
      throw UsageError("--cull-threshold must be a finite number >= 0, got '" + v + "'");
    }
    o.cull_threshold = t + 0.0;  // -0 becomes +0
  }
  return o;
}

namespace {
std::string lower_extension(const std::string& path) {
  auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

void check_image_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".exr") {
    throw InputError(path + ": unsupported output format '" + ext + "' (use .png or .exr)");
  }
}

void check_png_extension(const std::string& flag, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".png") {
    throw InputError("--" + flag + " " + path + ": unsupported output format '" + ext +
                     "' (use .png)");
  }
}

void check_aovs_output(const Args& args, const std::string& out_path) {
  if (args.has("aovs") && lower_extension(out_path) != ".exr")
    throw UsageError("--aovs needs an EXR output (--out F.exr): " + out_path +
                     " would hold only the beauty");
}

void check_distinct_files(const std::vector<std::pair<std::string, std::string>>& paths) {
  namespace fs = std::filesystem;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (std::size_t j = i + 1; j < paths.size(); ++j) {
      std::error_code e1, e2, e3;
      const fs::path a = fs::weakly_canonical(paths[i].second, e1);
      const fs::path b = fs::weakly_canonical(paths[j].second, e2);
      const bool same =
          (!e1 && !e2 && a == b) || fs::equivalent(paths[i].second, paths[j].second, e3);
      if (same)
        throw UsageError("--" + paths[i].first + " and --" + paths[j].first +
                         " name the same file (" + paths[j].second + "); give each its own path");
    }
  }
}

bool wants_lights_channel(const Args& args, const std::string& out_path) {
  return lower_extension(out_path) == ".exr" && (args.has("aovs") || args.has("cull-threshold"));
}

ShadeOutputs::ShadeOutputs(std::size_t samples, bool aovs, bool lights) {
  buffer_.resize(samples, aovs, lights);
}

std::vector<ImageLayer> ShadeOutputs::layers(bool lights_channel) {
  std::vector<ImageLayer> layers{{"", buffer_.rgb.data()}};
  if (!buffer_.ambient.empty()) {
    layers.push_back({"ambient", buffer_.ambient.data()});
    layers.push_back({"diffuse", buffer_.diffuse.data()});
    layers.push_back({"specular", buffer_.specular.data()});
  }
  if (lights_channel && !buffer_.lights.empty()) {
    // Exact: float holds every count up to 2^24.
    lights_float_.assign(buffer_.lights.begin(), buffer_.lights.end());
    layers.push_back({"lights", lights_float_.data(), 1});
  }
  return layers;
}

double kernel_seconds(const ShadeStats& stats) {
  return stats.kernel_seconds.value_or(std::numeric_limits<double>::quiet_NaN());
}

std::size_t shaded_samples(const Samples& samples) {
  if (samples.mask == nullptr) return samples.size();
  return static_cast<std::size_t>(std::count_if(samples.mask, samples.mask + samples.mask_count,
                                                [](std::uint8_t m) { return m != 0; }));
}

void print_cull_stats(std::ostream& out, const ShadeOptions& options, const ShadeStats& stats,
                      std::size_t samples, std::size_t shaded) {
  if (options.cull_threshold < 0.0) return;
  const double all = static_cast<double>(samples) * static_cast<double>(stats.lights);
  const double evaluated = static_cast<double>(shaded) * stats.mean_lights;
  const std::ios::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision();
  out << std::defaultfloat << std::setprecision(6) << "culling:     threshold "
      << options.cull_threshold << ", " << stats.tiles << " tiles\n"
      << std::fixed << std::setprecision(2) << "lights:      " << stats.mean_lights
      << " evaluated per sample on average, of " << stats.lights << "\n"
      << std::scientific << std::setprecision(3) << "cull bound:  " << stats.cull_bound
      << " per channel (summed upper bound of the lights left out)\n"
      << std::fixed << "cull time:   " << stats.cull_seconds * 1e3
      << " ms (tiling and light lists, in the total time)\n"
      << std::setprecision(2) << "evaluated:   " << evaluated / kernel_seconds(stats) / 1e9
      << " G sample-lights/s (the kernel's own: lights in the tile lists, kernel time)\n"
      << "all lights:  " << all / kernel_seconds(stats) / 1e9 << " G sample-lights/s (samples x "
      << stats.lights << " lights, kernel time), "
      << all / (kernel_seconds(stats) + stats.cull_seconds) / 1e9 << " with the culling time\n";
  out.flags(flags);
  out.precision(precision);
}

}  // namespace clshade::cli
