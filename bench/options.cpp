#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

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

}  // namespace

Options parse_options(const std::vector<std::string>& args) {
  Options o;
  o.modes = all_modes();
  const std::vector<std::string> valued = {"samples",   "lights", "shininess",   "specular-model",
                                           "precision", "device", "repetitions", "warmup"};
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
    if (a == "--specialisation") {
      o.specialisation = true;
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
  if (values.count("device")) o.device = values["device"];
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
        "reference, a scalar float loop, an OpenMP loop, a naive OpenCL kernel) and against the\n"
        "device's roofline, on one seeded scene and sample set.\n"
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
        "  --specialisation       instead: scene-specialised against generic kernels on four\n"
        "                         scene families, with cold build, disk-cache and memory-cache\n"
        "                         times and break-even frames (default 1048576 samples and\n"
        "                         precise only; --lights, --shininess, --specular-model do not\n"
        "                         apply; the disk cache is a temporary directory for the run)\n"
        "  --help                 this text\n"
        "\n"
        "Each clshade mode runs in the kernel shape the library picks and in the other shape.\n"
        "The single-threaded peers and the naive kernel run on a 1/16 subset of the samples\n"
        "(at least 65536) and their times are scaled to the full count; every clshade mode's\n"
        "errors are measured on the full set. Every build happens first; then the warm-up\n"
        "and timed rounds go round-robin over all rows (the roofline included), so load\n"
        "drift on a shared machine affects every row alike.\n"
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
