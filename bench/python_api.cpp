#include "python_api.hpp"

#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <utility>

#include "bench_scripts.hpp"
#include "clshade/scene.hpp"
#include "cost_model.hpp"
#include "subprocess.hpp"

namespace clshade::bench {

const char* const kInterleavedRow = "clshade precise interleaved (C++)";
const char* const kPythonApiRow = "clshade precise Python API";

namespace {

using Json = nlohmann::json;

// Both rows shade with these: the specialised kernel, which prepare() builds or loads, so that
// no timed call waits for a build or runs the generic kernel while one is under way.
ShadeOptions row_options() {
  ShadeOptions o;
  o.precision = Precision::Precise;
  o.specialise = Specialise::Always;
  return o;
}

// The bench samples as the (N, 3) arrays a Python caller has.
struct Interleaved {
  std::vector<float> positions, normals;
  Samples view() const {
    Samples s;
    s.positions = Vec3Input::interleaved(positions.data(), positions.size() / 3);
    s.normals = Vec3Input::interleaved(normals.data(), normals.size() / 3);
    return s;
  }
};

std::shared_ptr<Interleaved> interleave(const BenchSamples& s) {
  auto in = std::make_shared<Interleaved>();
  in->positions.resize(3 * s.count);
  in->normals.resize(3 * s.count);
  for (std::size_t i = 0; i < s.count; ++i) {
    for (int j = 0; j < 3; ++j) {
      in->positions[3 * i + j] = s.plane(j)[i];
      in->normals[3 * i + j] = s.plane(3 + j)[i];
    }
  }
  return in;
}

Result base_row(const char* name) {
  Result r;
  r.name = name;
  r.kind = "clshade";
  r.precision = "precise";
  r.bytes_per_sample = bytes_per_sample(Storage::Float);
  return r;
}

class InterleavedMeasurement : public Measurement {
 public:
  InterleavedMeasurement(Context& context, const Workload& w, std::shared_ptr<Interleaved> in)
      : w_(w), shader_(context), in_(std::move(in)), r_(base_row(kInterleavedRow)) {
    r_.samples_timed = w.samples.count;
  }

  std::string name() const override { return r_.name; }

  void prepare() override {
    const PrepareStats p = shader_.prepare(w_.scene, row_options());
    r_.build_seconds_warm = p.seconds;
    r_.notes.push_back(
        "Shader::shade on (N, 3) interleaved float32 positions and normals "
        "(Vec3Input::interleaved, stride 12) into a reused output array, specialise always: "
        "the call " +
        std::string(kPythonApiRow) + " makes; end-to-end = its wall time");
  }

  void run(bool timed, bool last) override {
    std::vector<float>& rgb = w_.outputs.rgb_float;
    const std::size_t n = w_.samples.count;
    rgb.resize(std::max(rgb.size(), 3 * n));
    Outputs out;
    out.rgb = Span<float>(rgb.data(), 3 * n);
    const Samples s = in_->view();
    const auto t0 = std::chrono::steady_clock::now();
    const ShadeStats st = shader_.shade(w_.scene, s, out, row_options());
    const double wall = seconds_since(t0);
    r_.vector_width = st.vector_width;
    r_.shape = st.vector_width > 1 ? "vector" : "scalar";
    if (timed) {
      kernel_.push_back(kernel_seconds(st));
      total_.push_back(wall);
    }
    if (!last) return;
    r_.accuracy = w_.checker.compare(rgb.data(), 3 * n);
    r_.accuracy_samples = n;
  }

  Result result() const override {
    Result r = r_;
    if (!kernel_.empty()) {
      r.kernel = Summary::of(kernel_);
      r.end_to_end = Summary::of(total_);
    }
    return r;
  }

 private:
  const Workload& w_;
  Shader shader_;
  std::shared_ptr<Interleaved> in_;
  Result r_;
  std::vector<double> kernel_, total_;
};

class PythonApiMeasurement : public Measurement {
 public:
  PythonApiMeasurement(const Workload& w, std::shared_ptr<Interleaved> in, std::string python)
      : w_(w), in_(std::move(in)), python_(std::move(python)), r_(base_row(kPythonApiRow)) {
    r_.samples_timed = w.samples.count;
  }
  ~PythonApiMeasurement() override {
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }

  std::string name() const override { return r_.name; }

  void prepare() override {
    const std::string probe = "import clshade, numpy";
    if (run_command(shell_word(python_) + " -c " + shell_word(probe) + " >/dev/null 2>&1").second !=
        0) {
      skipped_ = "clshade (with numpy) not importable with " + python_ +
                 "; scripts/python-test.sh installs it into build/venv-python: pass "
                 "--python-api build/venv-python/bin/python";
      return;
    }
    write_inputs();
    // One process that builds or loads the program: its first call is the cold build.
    const Json j = run_script(2, 0, nullptr);
    r_.build_seconds_cold = j.at("warmup_seconds").at(0).get<double>();
    r_.notes.push_back("bench/peers/python_api.py with clshade " +
                       j.at("clshade_version").get<std::string>() + ", Python " +
                       j.at("python_version").get<std::string>() + ", numpy " +
                       j.at("numpy_version").get<std::string>() +
                       ": rgb = ctx.shade(scene, positions, normals, precision=\"precise\", "
                       "specialise=\"always\") on (N, 3) float32 arrays, a new output array "
                       "per call; end-to-end = the call's wall time in Python");
    r_.notes.push_back(
        "one Python process per bench round: two untimed calls, then three timed; build = "
        "the first call of the first process (the program from clshade's disk cache, or "
        "built); compare with " +
        std::string(kInterleavedRow));
  }

  void run(bool timed, bool last) override {
    if (!skipped_.empty()) return;
    std::vector<float>& rgb = w_.outputs.rgb_float;
    const std::size_t n = w_.samples.count;
    if (last) rgb.resize(std::max(rgb.size(), 3 * n));
    const Json j = run_script(2, 3, last ? rgb.data() : nullptr);
    warm_.push_back(j.at("warmup_seconds").at(0).get<double>());
    if (timed) {
      for (double s : doubles(j, "end_to_end_seconds")) total_.push_back(s);
      for (double s : doubles(j, "kernel_seconds")) kernel_.push_back(s);
      for (double s : doubles(j, "total_seconds")) inner_.push_back(s);
    }
    for (const Json& c : j.at("converted_inputs")) converted_.push_back(c.get<std::string>());
    if (!last) return;
    r_.accuracy = w_.checker.compare(rgb.data(), 3 * n);
    r_.accuracy_samples = n;
  }

  Result result() const override {
    Result r = r_;
    if (!skipped_.empty()) {
      r.error = "skipped: " + skipped_;
      r.notes.clear();
      return r;
    }
    if (!kernel_.empty()) {
      r.kernel = Summary::of(kernel_);
      r.end_to_end = Summary::of(total_);
      r.library_seconds = Summary::of(inner_).median;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "inside the call, Shader::shade took %.2f ms (median ShadeStats::"
                    "total_seconds); the binding added %.2f ms",
                    Summary::of(inner_).median * 1e3,
                    (r.end_to_end->median - Summary::of(inner_).median) * 1e3);
      r.notes.push_back(buf);
    }
    if (!warm_.empty()) r.build_seconds_warm = Summary::of(warm_).median;
    r.notes.push_back(converted_.empty()
                          ? "no input was converted: the arrays reached the library in place"
                          : "inputs converted (copied) by the package: " + converted_.front());
    return r;
  }

 private:
  void write_inputs() {
    std::string tmp =
        std::filesystem::temp_directory_path().string() + "/clshade-bench-python-XXXXXX";
    if (!mkdtemp(tmp.data()))
      throw std::runtime_error("mkdtemp " + tmp + ": " + std::strerror(errno));
    dir_ = tmp;
    const std::string scene = scene_to_json(w_.scene.desc());
    write_file(dir_ + "/scene.json", scene.data(), scene.size());
    write_file(dir_ + "/positions.f32", in_->positions.data(), in_->positions.size() * 4);
    write_file(dir_ + "/normals.f32", in_->normals.data(), in_->normals.size() * 4);
    for (const auto& f : embedded::bench_scripts) {
      if (std::string(f.name) == "python_api.py")
        write_file(dir_ + "/python_api.py", f.text, std::strlen(f.text));
    }
  }

  Json run_script(int warmup, int repetitions, float* rgb) {
    const std::string out_path = dir_ + "/rgb.f32", err_path = dir_ + "/stderr.txt";
    std::filesystem::remove(out_path);
    std::string command = shell_word(python_) + " " + shell_word(dir_ + "/python_api.py") +
                          " --data " + shell_word(dir_) + " --warmup " + std::to_string(warmup) +
                          " --repetitions " + std::to_string(repetitions);
    if (!w_.device.empty()) command += " --device " + shell_word(w_.device);
    if (rgb) command += " --output " + shell_word(out_path);
    const Json j = run_json_script(command, err_path, "python_api.py");
    if (rgb) {
      std::ifstream in(out_path, std::ios::binary);
      const std::size_t bytes = in_->positions.size() * sizeof(float);
      in.read(reinterpret_cast<char*>(rgb), static_cast<std::streamsize>(bytes));
      if (!in || static_cast<std::size_t>(in.gcount()) != bytes)
        throw std::runtime_error("python_api.py wrote no complete " + out_path);
    }
    return j;
  }

  const Workload& w_;
  std::shared_ptr<Interleaved> in_;
  std::string python_;
  Result r_;
  std::string dir_, skipped_;
  std::vector<double> kernel_, total_, inner_, warm_;
  std::vector<std::string> converted_;
};

const Result* find_measured(const std::vector<Result>& rows, const char* name) {
  for (const Result& r : rows)
    if (r.name == name && r.error.empty() && r.end_to_end && r.end_to_end->median > 0) return &r;
  return nullptr;
}

}  // namespace

std::vector<std::unique_ptr<Measurement>> make_python_api_measurements(Context& context,
                                                                       const Workload& w,
                                                                       const std::string& python) {
  auto in = interleave(w.samples);
  std::vector<std::unique_ptr<Measurement>> out;
  out.push_back(std::make_unique<InterleavedMeasurement>(context, w, in));
  out.push_back(std::make_unique<PythonApiMeasurement>(w, in, python));
  return out;
}

std::vector<Target> python_api_targets(const std::vector<Result>& rows) {
  const Result* py = find_measured(rows, kPythonApiRow);
  const Result* cpp = find_measured(rows, kInterleavedRow);
  Target t;
  t.name = "python_api_vs_cpp";
  t.description =
      "the Python API's ctx.shade end to end <= 1.05x Shader::shade on the same "
      "interleaved arrays (median wall times)";
  t.threshold = 1.05;
  t.unit = "x";
  t.comparison = "<=";
  if (py && cpp) {
    t.value = py->end_to_end->median / cpp->end_to_end->median;
    t.met = *t.value <= t.threshold;
  }
  // The same question asked inside each Python call, which no other process's timing noise
  // reaches: the call's wall time against the Shader::shade it made.
  Target b;
  b.name = "python_binding_overhead";
  b.description =
      "the Python API's ctx.shade end to end <= 1.05x the Shader::shade call inside it "
      "(median wall time over median ShadeStats::total_seconds, the same calls)";
  b.threshold = 1.05;
  b.unit = "x";
  b.comparison = "<=";
  if (py && py->library_seconds && *py->library_seconds > 0) {
    b.value = py->end_to_end->median / *py->library_seconds;
    b.met = *b.value <= b.threshold;
  }
  return {t, b};
}

}  // namespace clshade::bench
