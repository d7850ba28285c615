// The Python API rows: the bench scene shaded by Shader::shade on interleaved (N, 3) float32
// arrays, and the same call on the same arrays through the clshade Python package
// (peers/python_api.py, embedded in the bench, run with the Python of --python-api, one process
// per round), so that the binding's overhead shows; and the target that compares the two.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "measure.hpp"

namespace clshade::bench {

extern const char* const kInterleavedRow;  // "clshade precise interleaved (C++)"
extern const char* const kPythonApiRow;    // "clshade precise Python API"

// Both rows; the Python one is skipped, with how to get one, where `python` cannot import
// clshade.
std::vector<std::unique_ptr<Measurement>> make_python_api_measurements(Context& context,
                                                                       const Workload& w,
                                                                       const std::string& python);

// python_api_vs_cpp: the Python row's median end-to-end time over the C++ row's, at most 1.05;
// python_binding_overhead: the Python row's median end-to-end time over the median time of the
// Shader::shade calls inside it, at most 1.05. Not measured where a row is missing or failed.
std::vector<Target> python_api_targets(const std::vector<Result>& rows);

}  // namespace clshade::bench
