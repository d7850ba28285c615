#include <algorithm>
#include <cstdlib>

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
  return o;
}

void check_image_extension(const std::string& path) {
  auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png" && ext != ".exr") {
    throw InputError(path + ": unsupported output format '" + ext + "' (use .png or .exr)");
  }
}

}  // namespace clshade::cli
