// PoCL's program binaries, checked before clshade stores or loads one.
//
// PoCL 3.1 answers CL_PROGRAM_BINARIES with a bundle of the program's directory in its own
// kernel cache (program.bc, then each kernel's compiled work-group functions). Where that
// directory lost program.bc between the build and the query (the cache cleared while a build
// ran), the bundle holds an empty entry; loading such a bundle does not fail with an error
// but aborts the process, on an assertion in PoCL's pocl_binary.c. So a bundle in the layout
// PoCL 3.1 writes (its format version 9) is walked here, without unpacking anything, and one
// that PoCL could not load is neither stored nor loaded. Any other binary is the driver's to
// judge.
#pragma once

#include <cstddef>
#include <string>

namespace clshade::pocl_bundle {

enum class Verdict {
  Other,   // not a PoCL bundle of format version 9: nothing is known about it
  Whole,   // every entry and kernel record lies within the binary and is non-empty
  Broken,  // a version 9 bundle that PoCL 3.1 would abort on; `why` says what is wrong
};

Verdict check(const unsigned char* data, std::size_t size, std::string* why);

}  // namespace clshade::pocl_bundle
