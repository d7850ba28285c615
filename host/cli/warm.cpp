#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

#include "../lib/disk_cache.hpp"  // the library's cache counters: what each step did
#include "cli.hpp"
#include "clshade/errors.hpp"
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

// Enough samples for both kernels to run at their real local sizes: whole vector groups plus a
// scalar remainder for every vector width (an odd count).
SampleBuffer probe_samples() {
  SampleBuffer s;
  s.resize(33);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.px[i] = -0.5f + static_cast<float>(i) / 32.0f;
    s.py[i] = 0.0f;
    s.pz[i] = 0.0f;
    s.nx[i] = 0.0f;
    s.ny[i] = 0.0f;
    s.nz[i] = 1.0f;
  }
  return s;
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
    if (args.has("shape")) base.shape = parse_kernel_shape(args.get("shape"));
  } catch (const InputError& e) {
    throw UsageError(std::string(e.what()) + " (or 'all' for --precision)");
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

  std::string origin;
  const std::string dir = disk_cache::directory(&origin);
  std::cout << "device:  " << context.device().describe() << "\n"
            << "cache:   "
            << (dir.empty() ? "off (" + origin +
                                  "): programs are built, only the driver's own cache keeps them"
                            : dir + " (from " + origin + ")")
            << "\n";

  const SampleBuffer probe = probe_samples();
  std::vector<float> rgb(3 * probe.size());
  Outputs out;
  out.rgb = rgb.data();
  out.size = probe.size();
  std::size_t built = 0, hits = 0, failed = 0;
  for (const ShadeOptions& o : modes) {
    const disk_cache::Counters before = disk_cache::counters();
    double seconds = 0;
    {
      disk_cache::DeferStores defer;
      seconds = shader.prepare(scene, o);
    }
    const disk_cache::Counters prepared = disk_cache::counters();
    std::cout << std::left << std::setw(20) << mode_name(o) << " ";
    if (prepared.builds > before.builds) {
      ++built;
      std::cout << "built from source in " << ms(prepared.build_seconds - before.build_seconds);
      if (prepared.rejected > before.rejected) std::cout << " (the cache entry was invalid)";
    } else if (prepared.disk_loads > before.disk_loads) {
      ++hits;
      std::cout << "cache hit (disk) in " << ms(seconds);
    } else {
      ++hits;
      std::cout << "cache hit (memory)";
    }
    // The program is in memory now: what the probe measures is the driver's compile at the
    // first dispatch.
    const ShadeStats stats = shader.shade(scene, probe.view(), out, o);
    std::cout << "; first dispatch " << ms(stats.total_seconds);
    disk_cache::store_missing(context);
    const disk_cache::Counters done = disk_cache::counters();
    if (done.stores > prepared.stores)
      std::cout << "; stored in " << ms(done.store_seconds - prepared.store_seconds);
    if (done.store_failures > prepared.store_failures) {
      ++failed;
      std::cout << "; NOT stored";
    }
    std::cout << "\n";
  }
  std::cout << "warm: " << modes.size() << " programs, " << built << " built, " << hits
            << " cache hits\n";
  if (failed > 0) {
    throw Error(std::to_string(failed) + " of " + std::to_string(modes.size()) +
                " programs could not be stored in " + dir);
  }
  return 0;
}

}  // namespace clshade::cli
