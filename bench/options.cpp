#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <tuple>
#include <utility>

#include "cost_model.hpp"

namespace clshade::bench {
namespace {

const std::vector<Mode>& all_modes() {
  static const std::vector<Mode> modes = {{"reference", Precision::Reference, false},
                                          {"precise", Precision::Precise, false},
                                          {"fast", Precision::Fast, false},
                                          {"precise+half", Precision::Precise, true},
                                          {"fast+half", Precision::Fast, true}};
  return modes;
}

long long parse_integer(const std::string& name, const std::string& v, long long lo, long long hi) {
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0 || n < lo || n > hi) {
    throw UsageError("--" + name + " must be an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got '" + v + "'");
  }
  return n;
}

std::vector<Mode> parse_modes(const std::string& list) {
  std::vector<Mode> out;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    bool found = false;
    for (const Mode& m : all_modes()) {
      if (m.name != item) continue;
      for (const Mode& o : out)
        if (o.name == item) throw UsageError("--precision lists '" + item + "' twice");
      out.push_back(m);
      found = true;
    }
    if (!found) {
      throw UsageError("--precision: unknown mode '" + item +
                       "' (use reference, precise, fast, precise+half, fast+half)");
    }
  }
  if (out.empty()) throw UsageError("--precision needs at least one mode");
  return out;
}

// "WxH", each side in [1, 16384].
std::pair<int, int> parse_size(const std::string& name, const std::string& v) {
  const auto x = v.find('x');
  const std::string bad =
      "--" + name + " must be WIDTHxHEIGHT, each in [1, 16384], got '" + v + "'";
  if (x == std::string::npos) throw UsageError(bad);
  try {
    const auto w = parse_integer(name, v.substr(0, x), 1, 16384);
    const auto h = parse_integer(name, v.substr(x + 1), 1, 16384);
    return {static_cast<int>(w), static_cast<int>(h)};
  } catch (const UsageError&) {
    throw UsageError(bad);
  }
}

std::vector<unsigned> parse_counts(const std::string& name, const std::string& list) {
  std::vector<unsigned> out;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ','))
    out.push_back(static_cast<unsigned>(parse_integer(name, item, 1, 65536)));
  if (out.empty()) throw UsageError("--" + name + " needs at least one count");
  return out;
}

}  // namespace

Options parse_options(const std::vector<std::string>& args) {
  Options o;
  o.modes = all_modes();
  const std::vector<std::string> valued = {
      "samples",        "lights",         "shininess",   "specular-model",
      "precision",      "device",         "repetitions", "warmup",
      "cull-threshold", "cull-tile-size", "image",       "table-image",
      "target-lights",  "light-counts",   "python",      "python-api"};
  std::map<std::string, std::string> values;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
      continue;
    }
    if (a == "--json") {
      o.json = true;
      continue;
    }
    if (a == "--csv") {
      o.csv = true;
      continue;
    }
    if (a == "--no-peers") {
      o.peers = false;
      continue;
    }
    if (a == "--cold-builder") {
      o.cold_builder = true;
      continue;
    }
    if (a == "--specialisation") {
      o.specialisation = true;
      continue;
    }
    if (a == "--culling") {
      o.culling = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    std::string name = a.substr(2), value;
    const auto eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    bool known = false;
    for (const auto& v : valued) known = known || v == name;
    if (!known) throw UsageError("unknown option '" + a + "'");
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError("--" + name + " needs a value");
      value = args[++i];
    }
    values[name] = value;
  }
  if (o.json && o.csv) throw UsageError("--json and --csv are exclusive");
  if (o.specialisation && o.culling)
    throw UsageError("--specialisation and --culling are exclusive");
  if (values.count("cull-threshold") && (o.specialisation || o.culling))
    throw UsageError(std::string("--cull-threshold does not combine with --") +
                     (o.culling ? "culling, which sweeps its own thresholds"
                                : "specialisation, whose families are measured unculled"));
  if (o.cold_builder && !o.specialisation)
    throw UsageError("--cold-builder only applies to --specialisation");
  if (!o.culling) {
    for (const char* study_option : {"image", "table-image", "target-lights", "light-counts"}) {
      if (values.count(study_option))
        throw UsageError(std::string("--") + study_option + " only applies to --culling");
    }
  }
  if (values.count("cull-tile-size") && !o.culling && !values.count("cull-threshold"))
    throw UsageError("--cull-tile-size needs --cull-threshold or --culling");
  if (o.culling) {
    for (const char* scene_option : {"samples", "lights", "shininess", "specular-model"}) {
      if (values.count(scene_option))
        throw UsageError(std::string("--") + scene_option +
                         " does not combine with --culling, which shades the demo G-buffer "
                         "with its own lights (see --image, --target-lights, --light-counts)");
    }
    if (!values.count("precision")) o.modes = parse_modes("precise");
    if (!values.count("repetitions")) o.repetitions = 3;
    // Every configuration is built and first dispatched on a probe before the rounds, and one
    // unculled frame of the largest set takes seconds: a warm-up round would only add minutes.
    if (!values.count("warmup")) o.warmup = 0;
  }
  if (o.specialisation) {
    for (const char* scene_option : {"lights", "shininess", "specular-model"}) {
      if (values.count(scene_option))
        throw UsageError(std::string("--") + scene_option +
                         " does not combine with --specialisation, whose families fix their "
                         "own scenes");
    }
    if (!values.count("samples")) o.samples = kSpecialisationSamples;
    if (!values.count("precision")) o.modes = parse_modes("precise");
  }

  if (values.count("samples"))
    o.samples = static_cast<std::size_t>(parse_integer("samples", values["samples"], 1, 1 << 28));
  if (values.count("lights")) {
    try {
      o.lights = parse_light_mix(values["lights"]);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--lights: ") + e.what());
    }
  }
  if (values.count("shininess")) {
    const std::string& v = values["shininess"];
    char* end = nullptr;
    const double p = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(p) || p < 0.0 || p > 1e4)
      throw UsageError("--shininess must be a number in [0, 10000], got '" + v + "'");
    o.shininess = static_cast<float>(p);
  }
  if (values.count("specular-model")) {
    const std::string& v = values["specular-model"];
    if (v == "phong")
      o.specular_model = SpecularModel::Phong;
    else if (v == "blinn")
      o.specular_model = SpecularModel::Blinn;
    else
      throw UsageError("--specular-model must be phong or blinn, got '" + v + "'");
  }
  if (values.count("precision")) o.modes = parse_modes(values["precision"]);
  if (o.culling && (o.modes.size() != 1 || o.modes[0].half_storage ||
                    o.modes[0].precision == Precision::Reference))
    throw UsageError("--culling measures one float mode: --precision precise or fast");
  if (values.count("cull-threshold")) {
    const std::string& v = values["cull-threshold"];
    char* end = nullptr;
    const double t = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(t) || t < 0.0)
      throw UsageError("--cull-threshold must be a finite number >= 0, got '" + v + "'");
    o.cull_threshold = t;
  }
  if (values.count("cull-tile-size")) {
    const long long t = parse_integer("cull-tile-size", values["cull-tile-size"], 0, 4096);
    if (t != 0 && (t < 16 || (t & (t - 1)) != 0))
      throw UsageError("--cull-tile-size must be 0 or a power of two in [16, 4096], got '" +
                       values["cull-tile-size"] + "'");
    o.cull_tile_size = static_cast<unsigned>(t);
  }
  if (values.count("image"))
    std::tie(o.image_width, o.image_height) = parse_size("image", values["image"]);
  if (values.count("table-image"))
    std::tie(o.table_width, o.table_height) = parse_size("table-image", values["table-image"]);
  if (values.count("target-lights"))
    o.target_lights =
        static_cast<unsigned>(parse_integer("target-lights", values["target-lights"], 128, 65536));
  if (values.count("light-counts"))
    o.light_counts = parse_counts("light-counts", values["light-counts"]);
  if (values.count("device")) o.device = values["device"];
  if (values.count("python")) {
    if (values["python"].empty()) throw UsageError("--python needs a path");
    o.python = values["python"];
  }
  if (values.count("python-api")) {
    if (values["python-api"].empty()) throw UsageError("--python-api needs a path");
    o.python_api = values["python-api"];
  }
  if (values.count("repetitions"))
    o.repetitions = static_cast<int>(parse_integer("repetitions", values["repetitions"], 1, 1000));
  if (values.count("warmup"))
    o.warmup = static_cast<int>(parse_integer("warmup", values["warmup"], 0, 100));
  return o;
}

std::string usage_text() {
  std::ostringstream os;
  os << "usage: clshade-bench [options]\n"
        "\n"
        "Measures clshade's shading kernels in every precision mode against peers (the double\n"
        "reference, a scalar float loop, an OpenMP loop, a naive OpenCL kernel, Halide and\n"
        "Dr.Jit) and against the device's roofline, on one seeded scene and sample set.\n"
        "\n"
        "options:\n"
        "  --samples N            samples in the unit cube (default 4194304)\n"
        "  --lights MIX           e.g. point=8,spot=4,directional=1 (default point=8)\n"
        "  --shininess P          specular exponent of the material (default 32)\n"
        "  --specular-model M     phong or blinn (default phong)\n"
        "  --precision LIST       comma-separated subset of reference,precise,fast,\n"
        "                         precise+half,fast+half (default all)\n"
        "  --device D             P:D, gpu, cpu or a name substring (default CLSHADE_DEVICE,\n"
        "                         else the first GPU, else the first CPU)\n"
        "  --repetitions R        timed runs per measurement (default 5)\n"
        "  --warmup W             untimed runs before them (default 1)\n"
        "  --json                 print one JSON document on stdout instead of the table\n"
        "  --csv                  print the results as CSV on stdout instead of the table\n"
        "  --no-peers             skip the peers (the roofline is still measured)\n"
        "  --python PATH          the Python that runs the Dr.Jit peer (default python3 on\n"
        "                         PATH); it must import drjit and numpy, else the Dr.Jit\n"
        "                         rows are skipped: scripts/venv.sh makes such a Python,\n"
        "                         build/venv/bin/python\n"
        "  --python-api PATH      the Python of the row \"clshade precise Python API\" (default\n"
        "                         --python); it must import clshade, else the row is skipped:\n"
        "                         scripts/python-test.sh makes build/venv-python/bin/python\n"
        "  --specialisation       instead: scene-specialised against generic kernels on four\n"
        "                         scene families, with cold build, disk-cache and memory-cache\n"
        "                         times and break-even frames (default 1048576 samples and\n"
        "                         precise only; --lights, --shininess, --specular-model do not\n"
        "                         apply; the disk cache is a temporary directory for the run)\n"
        "  --cold-builder         --specialisation: the background builder starts at the first\n"
        "                         build that needs it (default: with the run's Context, by\n"
        "                         Context::start_background_builder, as an interactive\n"
        "                         application starts it)\n"
        "  --cull-threshold T     shade every clshade measurement culled at T (finite, >= 0;\n"
        "                         ShadeOptions::cull_threshold) and, in the same rounds,\n"
        "                         unculled: each row carries both; rates are then whole\n"
        "                         Shader::shade calls (light lists included), kernel-only\n"
        "                         rates beside them; the peers stay unculled\n"
        "  --cull-tile-size N     ShadeOptions::cull_tile_size for the culled runs (0: the\n"
        "                         library's choice, else a power of two in [16, 4096])\n"
        "  --culling              instead: the light-culling study on the demo G-buffer: the\n"
        "                         target (--target-lights point and spot lights with ranges,\n"
        "                         about 64 reaching each sample, culled at T = 0 against\n"
        "                         unculled) and the table of thresholds 1/256 to 1/65536\n"
        "                         against light counts without ranges (precise only by default;\n"
        "                         no warm-up and 3 timed rounds; --samples, --lights, "
        "--shininess,\n"
        "                         --specular-model do not apply)\n"
        "  --image WxH            --culling: the target's G-buffer (default 1000x1000)\n"
        "  --table-image WxH      --culling: the table's G-buffer (default 512x512)\n"
        "  --target-lights N      --culling: the target's light count (default 4096)\n"
        "  --light-counts LIST    --culling: the table's light counts\n"
        "                         (default 64,256,1024,4096,16384)\n"
        "  --help                 this text\n"
        "\n"
        "Each clshade mode runs in the kernel shape the library picks and in the other shape.\n"
        "The single-threaded peers and the naive kernel run on a 1/16 subset of the samples\n"
        "(at least 65536) and their times are scaled to the full count; every clshade mode's\n"
        "errors are measured on the full set. Every build happens first; then the warm-up\n"
        "and timed rounds go round-robin over all rows (the roofline included), so load\n"
        "drift on a shared machine affects every row alike. The Halide and Dr.Jit peers run\n"
        "on every sample; Dr.Jit runs as one Python process per round. A Halide row is\n"
        "skipped where CMake found no Halide, a Dr.Jit row where --python lacks drjit, and\n"
        "the squaring rows for a non-integer shininess.\n"
        "\n"
        "columns:\n"
        "  G s-l/s     10^9 sample-lights per second: samples x lights / median kernel time\n"
        "  GB/s        bytes the kernel must move / median kernel time\n"
        "  GFLOP/s     nominal flops of the model / median kernel time\n"
        "  %roof       achieved sample-lights/s as a percentage of the roofline bound:\n"
        "              min(peak FMA rate / flops, streaming bandwidth / bytes)\n"
        "  errors      against the double reference over every rgb value: max |out - ref|,\n"
        "              max |out - ref| / max(|ref|, 1e-3), 99.9th percentile of |out - ref|,\n"
        "              largest 8-bit sRGB code difference after clamping to [0, 1], and the\n"
        "              count of non-finite values\n"
        "\n"
        "flop count (per sample-light, Phong / Blinn-Phong):\n"
        "  directional "
     << flops_per_sample_light(LightType::Directional, SpecularModel::Phong) << " / "
     << flops_per_sample_light(LightType::Directional, SpecularModel::Blinn) << ", point "
     << flops_per_sample_light(LightType::Point, SpecularModel::Phong) << " / "
     << flops_per_sample_light(LightType::Point, SpecularModel::Blinn) << ", spot "
     << flops_per_sample_light(LightType::Spot, SpecularModel::Phong) << " / "
     << flops_per_sample_light(LightType::Spot, SpecularModel::Blinn) << "\n  plus per sample "
     << flops_per_sample(SpecularModel::Phong) << " / " << flops_per_sample(SpecularModel::Blinn)
     << "; add, sub, mul, div, sqrt, rsqrt count 1, an FMA 2, pow " << kPowFlops
     << ",\n  compares and selects 0.\n"
        "bytes per sample: 6 input values read (position, normal) + 3 rgb values written:\n"
        "  36 B in float32, 18 B with half storage, 48 B for reference (double outputs).\n"
        "\n"
        "Exit codes: 0 success, 2 bad usage, 1 runtime failure.\n";
  return os.str();
}

}  // namespace clshade::bench
