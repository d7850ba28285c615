// Runs the Dr.Jit peer (peers/drjit_peer.py, embedded in the bench) with the Python given by
// --python. Dr.Jit lives in Python, so the bench hands it files: the scene as JSON and the six
// sample planes as raw float32, written once into a temporary directory; the script answers
// with JSON on stdout and its rgb in a file.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_scripts.hpp"
#include "peers.hpp"
#include "subprocess.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::json;

Json vec3(const float* v) { return Json::array({v[0], v[1], v[2]}); }

Json scene_json(const HostScene& s, std::size_t count) {
  Json j;
  j["count"] = count;
  j["eye"] = vec3(s.eye);
  j["global_ambient"] = vec3(s.global_ambient);
  j["blinn"] = s.blinn;
  j["ka"] = vec3(s.ka);
  j["kd"] = vec3(s.kd);
  j["ks"] = vec3(s.ks);
  j["ke"] = vec3(s.ke);
  j["shininess"] = s.shininess;
  Json lights = Json::array();
  for (const HostLight& l : s.lights) {
    Json o;
    o["type"] = l.type == LightType::Directional ? "directional"
                : l.type == LightType::Spot      ? "spot"
                                                 : "point";
    o["pos"] = vec3(l.pos);
    o["dir"] = vec3(l.dir);
    o["color"] = vec3(l.color);
    o["ambient"] = vec3(l.ambient);
    o["att"] = Json::array({l.att_c, l.att_l, l.att_q});
    o["has_cone"] = l.has_cone;
    o["cos_cutoff"] = l.cos_cutoff;
    o["exponent"] = l.exponent;
    lights.push_back(o);
  }
  j["lights"] = lights;
  return j;
}
}  // namespace

DrJitPeer::DrJitPeer(std::string python, const HostScene& scene, const PlanarSamples& in)
    : python_(std::move(python)), scene_(scene), in_(in) {}

DrJitPeer::~DrJitPeer() {
  if (dir_.empty()) return;
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

const std::string& DrJitPeer::unavailable() {
  if (probed_) return unavailable_;
  probed_ = true;
  const std::string probe =
      "import sys, numpy, drjit; sys.exit(0 if drjit.has_backend(drjit.JitBackend.LLVM) else 3)";
  const int rc =
      run_command(shell_word(python_) + " -c " + shell_word(probe) + " >/dev/null 2>&1").second;
  if (rc == 3) {
    unavailable_ = "drjit imports with " + python_ +
                   " but its LLVM backend found no libLLVM 15 or newer (Debian 12: libllvm15, "
                   "which pocl-opencl-icd brings; or set DRJIT_LIBLLVM_PATH)";
  } else if (rc != 0) {
    unavailable_ = "drjit (with numpy) not importable with " + python_ +
                   "; run scripts/venv.sh and pass --python build/venv/bin/python";
  }
  return unavailable_;
}

void DrJitPeer::write_inputs() {
  std::string tmp = std::filesystem::temp_directory_path().string() + "/clshade-bench-drjit-XXXXXX";
  if (!mkdtemp(tmp.data()))
    throw std::runtime_error("mkdtemp " + tmp + ": " + std::strerror(errno));
  dir_ = tmp;
  const std::string text = scene_json(scene_, in_.count).dump(1);
  write_file(dir_ + "/scene.json", text.data(), text.size());
  const float* planes[6] = {in_.px, in_.py, in_.pz, in_.nx, in_.ny, in_.nz};
  const char* names[6] = {"px", "py", "pz", "nx", "ny", "nz"};
  for (int i = 0; i < 6; ++i)
    write_file(dir_ + "/" + names[i] + ".f32", planes[i], in_.count * sizeof(float));
  for (const auto& f : embedded::bench_scripts) {
    if (std::string(f.name) == "drjit_peer.py")
      write_file(dir_ + "/drjit_peer.py", f.text, std::strlen(f.text));
  }
}

DrJitPeer::Run DrJitPeer::run(const std::string& variant, int warmup, int repetitions, float* rgb) {
  if (dir_.empty()) write_inputs();
  const std::string out_path = dir_ + "/rgb.f32";
  const std::string err_path = dir_ + "/stderr.txt";
  std::filesystem::remove(out_path);
  std::string command = shell_word(python_) + " " + shell_word(dir_ + "/drjit_peer.py") +
                        " --data " + shell_word(dir_) + " --variant " + shell_word(variant) +
                        " --warmup " + std::to_string(warmup) + " --repetitions " +
                        std::to_string(repetitions);
  if (rgb) command += " --output " + shell_word(out_path);
  const Json j = run_json_script(command, err_path, "drjit_peer.py");
  Run r;
  if (j.contains("skipped")) {
    r.skipped = j["skipped"].get<std::string>();
    return r;
  }
  r.build_seconds = doubles(j, "build_seconds");
  r.kernel_seconds = doubles(j, "kernel_seconds");
  r.trace_seconds = doubles(j, "trace_seconds");
  r.end_to_end_seconds = doubles(j, "end_to_end_seconds");
  for (const Json& x : j.at("kernel_cache_disk")) r.kernel_cache_disk.push_back(x.get<bool>());
  r.threads = j.at("threads").get<int>();
  r.fast_math = j.at("fast_math").get<bool>();
  r.versions = "drjit " + j.at("drjit_version").get<std::string>() + ", numpy " +
               j.at("numpy_version").get<std::string>();
  if (rgb) {
    std::ifstream in(out_path, std::ios::binary);
    const std::size_t bytes = 3 * in_.count * sizeof(float);
    in.read(reinterpret_cast<char*>(rgb), static_cast<std::streamsize>(bytes));
    if (!in || static_cast<std::size_t>(in.gcount()) != bytes)
      throw std::runtime_error("drjit_peer.py wrote no complete " + out_path);
  }
  return r;
}

}  // namespace clshade::bench
