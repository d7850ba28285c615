// What the OpenCL driver charges for a new program whatever its code: the build from source and
// the compile at the first launch of a one-line kernel, on the run's warm Context. On PoCL both
// are mostly fixed work (Clang reads the OpenCL C header, the kernel library is linked, a
// work-group function is compiled and linked), so this is the least any specialised program
// costs, and with the specialised kernel's saving per frame, the least its break-even can be.
#pragma once

#include "clshade/context.hpp"

namespace clshade::bench {

struct DriverFloor {
  int programs = 0;                   // one-line programs built, each new to every cache
  double build_seconds = 0.0;         // median clBuildProgram
  double first_launch_seconds = 0.0;  // median first launch (one work-group of 64), to its end
  double seconds() const { return build_seconds + first_launch_seconds; }
};

DriverFloor measure_driver_floor(Context& context, int programs);

}  // namespace clshade::bench
