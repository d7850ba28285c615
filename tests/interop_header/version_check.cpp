// Compiled, not linked, by expect_version_error.cmake: with a target version below OpenCL 1.2,
// clshade/opencl_interop.hpp must stop with its own #error; with 1.2 it must compile.
#include "clshade/opencl_interop.hpp"

int main() { return clshade::opencl_context(clshade::Context()) != nullptr ? 0 : 1; }
