// Assembling and building the shading program.
#include "program_cache.hpp"

#include <gtest/gtest.h>

#include "clshade/errors.hpp"

namespace clshade {
namespace {

TEST(ProgramCache, InlinesEveryEmbeddedIncludeSoTheDriverNeedsNoFiles) {
  // Each kernel is a program of its own: its entry file holds it and no other kernel, so that a
  // new feature set compiles only the plain kernel (a program's stored binary holds every
  // kernel's compiled work-group function).
  const char* kernels[][2] = {{"shade.cl", "shade"},
                              {"shade_general.cl", "shade_general"},
                              {"validate_samples.cl", "validate_samples"}};
  for (const auto& k : kernels) {
    const std::string src = kernel_source(k[0]);
    EXPECT_EQ(src.find("#include \""), std::string::npos) << k[0];
    // The layout header's structs and the kernel are there.
    EXPECT_NE(src.find("clshade_light_f32"), std::string::npos) << k[0];
    EXPECT_NE(src.find(std::string("__kernel void ") + k[1] + "("), std::string::npos) << k[0];
    for (const auto& other : kernels)
      if (other[1] != k[1])
        EXPECT_EQ(src.find(std::string("__kernel void ") + other[1] + "("), std::string::npos)
            << k[0] << " and " << other[1];
    // What the kernels share is there.
    EXPECT_NE(src.find("int shade_samples("), std::string::npos) << k[0];
    // Line markers keep compiler messages pointing at the real files.
    EXPECT_NE(src.find("#line 1 \"model.cl\""), std::string::npos) << k[0];
  }
}

TEST(ProgramCache, UnknownKernelFileIsAnError) { EXPECT_THROW(kernel_source("nope.cl"), Error); }

TEST(ProgramCache, BuildsOncePerOptionsString) {
  Context ctx;
  const std::string options = "-cl-std=CL1.2 -DCLSHADE_PRECISION=1 -DCLSHADE_LANES=8";
  double first = -1, second = -1;
  ProgramEntry& a = get_program(context_impl(ctx), "shade.cl", options, &first);
  ProgramEntry& b = get_program(context_impl(ctx), "shade.cl", options, &second);
  EXPECT_EQ(&a, &b);
  EXPECT_GT(first, 0.0);
  EXPECT_EQ(second, 0.0);
}

TEST(ProgramCache, BuildFailureCarriesTheCallTheErrorNameTheOptionsAndTheLog) {
  Context ctx;
  // float5 does not exist: the vector shape fails to compile.
  const std::string options = "-cl-std=CL1.2 -DCLSHADE_PRECISION=1 -DCLSHADE_LANES=5";
  try {
    get_program(context_impl(ctx), "shade.cl", options);
    FAIL() << "expected OpenCLError";
  } catch (const OpenCLError& e) {
    EXPECT_EQ(e.code(), -11);  // CL_BUILD_PROGRAM_FAILURE
    const std::string msg = e.what();
    EXPECT_NE(msg.find("clBuildProgram(shade.cl)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-DCLSHADE_LANES=5"), std::string::npos) << msg;
    EXPECT_FALSE(e.build_log().empty());
    // The compiler's messages name the kernel file they are about (the #line markers).
    EXPECT_NE(e.build_log().find("lanes.h"), std::string::npos) << e.build_log();
  }
}

TEST(ProgramCache, ErrorNamesAreReadable) {
  EXPECT_EQ(opencl_error_name(-5), "CL_OUT_OF_RESOURCES");
  EXPECT_EQ(opencl_error_name(-54), "CL_INVALID_WORK_GROUP_SIZE");
  EXPECT_EQ(opencl_error_name(-9999), "CL_UNKNOWN_ERROR(-9999)");
}

}  // namespace
}  // namespace clshade
