#include "program_cache.hpp"

#include <chrono>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>

#include "clshade/errors.hpp"
#include "clshade_kernels.hpp"

namespace clshade {

namespace {

const char* find_embedded(const std::string& name) {
  for (const auto& f : embedded::clshade_kernels)
    if (name == f.name) return f.text;
  return nullptr;
}

void append_inlined(const std::string& name, std::string& out, std::set<std::string>& stack) {
  const char* text = find_embedded(name);
  if (!text) throw Error("kernel file '" + name + "' is not embedded in the library");
  if (!stack.insert(name).second) throw Error("kernel file '" + name + "' includes itself");
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  out += "#line 1 \"" + name + "\"\n";
  while (std::getline(in, line)) {
    ++line_no;
    const char* p = line.c_str();
    while (*p == ' ' || *p == '\t') ++p;
    if (std::strncmp(p, "#include \"", 10) == 0) {
      const char* begin = p + 10;
      const char* end = std::strchr(begin, '"');
      if (end) {
        append_inlined(std::string(begin, end), out, stack);
        // Keep compiler messages pointing at the right line of the including file.
        out += "#line " + std::to_string(line_no + 1) + " \"" + name + "\"\n";
        continue;
      }
    }
    out += line;
    out += '\n';
  }
  stack.erase(name);
}

}  // namespace

std::string kernel_source(const std::string& entry) {
  std::string out;
  std::set<std::string> stack;
  append_inlined(entry, out, stack);
  return out;
}

cl::Program& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                         double* build_seconds) {
  const std::string source = kernel_source(entry);
  const std::string key =
      options + "\n" + entry + "\n" + std::to_string(std::hash<std::string>{}(source));
  auto it = ctx.programs.find(key);
  if (it != ctx.programs.end()) {
    if (build_seconds) *build_seconds = 0.0;
    return it->second;
  }
  auto t0 = std::chrono::steady_clock::now();
  cl::Program program = cl_call([&] { return cl::Program(ctx.context, source); });
  try {
    program.build(std::vector<cl::Device>{ctx.device}, options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(ctx.device);
    } catch (const cl::Error&) {
    }
    throw OpenCLError("clBuildProgram(" + entry + ")", e.err(), log, options);
  }
  if (build_seconds) {
    *build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return ctx.programs.emplace(key, std::move(program)).first->second;
}

}  // namespace clshade
