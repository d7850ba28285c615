// clshade: shade G-buffers and render the demo scene on an OpenCL device.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "clshade/errors.hpp"

namespace {

const char* kUsage =
    "usage: clshade <command> [options]\n"
    "\n"
    "commands:\n"
    "  render    render the embedded demo scene to a PNG or EXR image\n"
    "  shade     shade an OpenEXR G-buffer with a JSON scene\n"
    "  devices   list OpenCL platforms and devices\n"
    "  warm      build a scene's programs into the on-disk program cache ahead of time\n"
    "\n"
    "`clshade <command> --help` describes each command's options.\n"
    "Exit codes: 0 success, 2 bad usage or bad input, 1 runtime failure.\n"
    "CLSHADE_DEVICE selects the device when --device is not given (P:D, gpu, cpu or a name).\n"
    "render and shade build a new feature set's specialised program in the background for\n"
    "later runs, at the lowest priority (CLSHADE_BUILDER_NICE, 19 unless set).\n";

// `render` and `shade` shade once and exit: a specialised program that their helper builds in
// the background serves later runs, never this one, so the helper's session gets the lowest
// priority (unless CLSHADE_BUILDER_NICE says otherwise) and takes no core from this run, or
// from the runs that follow it while it builds.
void build_in_background_for_later_runs() { ::setenv("CLSHADE_BUILDER_NICE", "19", 0); }

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  try {
    if (command == "render" || command == "shade") build_in_background_for_later_runs();
    if (command == "render") return clshade::cli::run_render(args);
    if (command == "shade") return clshade::cli::run_shade(args);
    if (command == "devices") return clshade::cli::run_devices(args);
    if (command == "warm") return clshade::cli::run_warm(args);
    if (command == "--help" || command == "-h" || command == "help") {
      std::cout << kUsage;
      return 0;
    }
    std::cerr << "clshade: unknown command '" << command << "'\n\n" << kUsage;
    return 2;
  } catch (const clshade::cli::UsageError& e) {
    std::cerr << "clshade " << command << ": " << e.what() << "\n(see clshade " << command
              << " --help)\n";
    return 2;
  } catch (const clshade::InputError& e) {
    std::cerr << "clshade " << command << ": error: " << e.what() << "\n";
    return 2;
  } catch (const clshade::Error& e) {
    std::cerr << "clshade " << command << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "clshade " << command << ": unexpected error: " << e.what() << "\n";
    return 1;
  }
}
