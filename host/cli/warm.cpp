#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

#include "cli.hpp"
#include "clshade/errors.hpp"
#include "clshade/program_cache.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade::cli {

namespace {
const char* kHelp =
    "usage: clshade warm --scene S.json [--device D] [--precision P|all] [--shape S] [--half]\n"
    "Builds the programs that `clshade shade --scene S.json` with the same options uses and\n"
    "stores them in the on-disk program cache, so that later runs load them in milliseconds\n"
    "instead of compiling for about a second each. Each program also shades a few samples once:\n"
    "drivers such as PoCL compile part of a kernel at its first dispatch, and that is stored too.\n"
    "  --scene S        JSON scene file (docs/SCENE_FORMAT.md); kernels are specialised to the\n"
    "                   features a scene uses, so warm each scene (or feature set) you shade\n"
    "  --device D       OpenCL device: P:D, gpu, cpu or part of a name\n"
    "  --precision P    reference, precise (default), fast, or all (all skips reference on\n"
    "                   devices without fp64, and with --half)\n"
    "  --shape S        kernel shape: auto (default), vector or scalar\n"
    "  --half           the half-storage programs (ShadeOptions::half_storage)\n"
    "The cache lives in $CLSHADE_CACHE_DIR, else $XDG_CACHE_HOME/clshade, else\n"
    "~/.cache/clshade; CLSHADE_CACHE_DIR=off turns it off. Prints one line per program, then\n"
    "\"warm: N programs, B built, H cache hits\". Exit code 1 when a program could not be "
    "stored.\n";

std::string mode_name(const ShadeOptions& o) {
  std::string s = std::string(to_string(o.precision)) + "/" + to_string(o.shape);
  if (o.half_storage) s += "+half";
  return s;
}

std::string ms(double seconds) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << seconds * 1e3 << " ms";
  return os.str();
}

}  // namespace

int run_warm(const std::vector<std::string>& argv) {
  Args args(argv, {"scene", "device", "precision", "shape"}, {"half"});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const std::string scene_path = args.require("scene");
  const std::string precision = args.get("precision", "precise");
  const bool all = precision == "all";
  ShadeOptions base;
  try {
    if (!all) base.precision = parse_precision(precision);
  } catch (const InputError& e) {
    throw UsageError(std::string(e.what()) + " (or 'all' for --precision)");
  }
  try {
    if (args.has("shape")) base.shape = parse_kernel_shape(args.get("shape"));
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  base.half_storage = args.has("half");
  if (base.half_storage && !all && base.precision == Precision::Reference) {
    throw UsageError("--half combines with 'precise' or 'fast', not 'reference'");
  }
  const Scene scene = Scene::from_json_file(scene_path);

  Context context(args.get("device"));
  Shader shader(context);
  std::vector<ShadeOptions> modes;
  for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast}) {
    if (all ? (p == Precision::Reference && (base.half_storage || !context.device().has_fp64))
            : p != base.precision)
      continue;
    ShadeOptions o = base;
    o.precision = p;
    modes.push_back(o);
  }

  const ProgramCacheLocation cache = program_cache_location();
  std::cout << "device:  " << context.device().describe() << "\n"
            << "cache:   "
            << (cache.enabled()
                    ? cache.directory + " (from " + cache.origin + ")"
                    : "off (" + cache.origin +
                          "): programs are built, only the driver's own cache keeps them")
            << "\n";

  std::size_t built = 0, hits = 0, failed = 0;
  for (const ShadeOptions& o : modes) {
    const ProgramCacheCounters before = program_cache_counters();
    const PrepareStats p = shader.prepare(scene, o);
    const ProgramCacheCounters after = program_cache_counters();
    std::cout << std::left << std::setw(20) << mode_name(o) << " ";
    if (p.source == PrepareStats::Source::Built) {
      ++built;
      std::cout << "built from source in " << ms(p.build_seconds);
      if (after.rejected > before.rejected) std::cout << " (the cache entry was invalid)";
    } else if (p.source == PrepareStats::Source::Disk) {
      ++hits;
      std::cout << "cache hit (disk) in " << ms(p.build_seconds);
    } else {
      ++hits;
      std::cout << "cache hit (memory)";
    }
    // Drivers such as PoCL compile each kernel's work-group function at its first launch.
    if (p.first_launch_seconds > 0) std::cout << "; first launch " << ms(p.first_launch_seconds);
    if (p.stored) std::cout << "; stored in " << ms(p.store_seconds);
    if (after.store_failures > before.store_failures) {
      ++failed;
      std::cout << "; NOT stored";
    }
    std::cout << "\n";
  }
  std::cout << "warm: " << modes.size() << " programs, " << built << " built, " << hits
            << " cache hits\n";
  if (failed > 0) {
    throw Error(std::to_string(failed) + " of " + std::to_string(modes.size()) +
                " programs could not be stored in " + cache.directory);
  }
  return 0;
}

}  // namespace clshade::cli
