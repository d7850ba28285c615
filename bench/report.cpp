#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

Json opt(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
}

// Whether the run is a --specialisation one, whose rows all carry the family keys (null where
// they do not apply, as in the roofline rows), so that every CSV line has the header's columns.
bool has_families(const std::vector<Result>& results) {
  for (const Result& r : results)
    if (!r.family.empty()) return true;
  return false;
}

// The rows' keys in order, shared by the JSON and the CSV.
Json flat_row(const Result& r, bool family_keys) {
  Json j;
  j["name"] = r.name;
  j["kind"] = r.kind;
  j["precision"] = r.precision;
  j["shape"] = r.shape.empty() ? Json(nullptr) : Json(r.shape);
  j["vector_width"] = r.vector_width ? Json(r.vector_width) : Json(nullptr);
  j["samples_timed"] = r.samples_timed ? Json(r.samples_timed) : Json(nullptr);
  j["time_scale"] = r.samples_timed ? Json(r.time_scale) : Json(nullptr);
  j["sample_lights_per_s"] = opt(r.sample_lights_per_s);
  j["gbytes_per_s"] = opt(r.gbytes_per_s);
  j["gflops_per_s"] = opt(r.gflops_per_s);
  j["percent_of_roofline"] = opt(r.percent_of_roofline);
  auto summary = [&](const char* prefix, const std::optional<Summary>& s) {
    const std::string p(prefix);
    j[p + "_median"] = s ? Json(s->median) : Json(nullptr);
    j[p + "_min"] = s ? Json(s->min) : Json(nullptr);
    j[p + "_max"] = s ? Json(s->max) : Json(nullptr);
  };
  summary("kernel_seconds", r.kernel);
  summary("end_to_end_seconds", r.end_to_end);
  j["build_seconds_cold"] = opt(r.build_seconds_cold);
  j["build_seconds_warm"] = opt(r.build_seconds_warm);
  j["bytes_per_sample"] = r.bytes_per_sample > 0 ? Json(r.bytes_per_sample) : Json(nullptr);
  const Accuracy* a = r.accuracy ? &*r.accuracy : nullptr;
  j["max_abs_err"] = a ? opt(a->max_abs) : Json(nullptr);
  j["max_rel_err"] = a ? opt(a->max_rel) : Json(nullptr);
  j["p999_abs_err"] = a ? opt(a->p999_abs) : Json(nullptr);
  j["max_8bit_diff"] = a ? Json(a->max_8bit_diff) : Json(nullptr);
  j["nonfinite"] = a ? Json(a->nonfinite) : Json(nullptr);
  j["accuracy_samples"] = a ? Json(r.accuracy_samples) : Json(nullptr);
  if (!family_keys) return j;
  j["family"] = r.family.empty() ? Json(nullptr) : Json(r.family);
  j["scene"] = r.scene.empty() ? Json(nullptr) : Json(r.scene);
  j["shininess"] = opt(r.shininess);
  j["specialised"] = r.specialised ? Json(*r.specialised) : Json(nullptr);
  j["build_seconds_warm_disk"] = opt(r.build_seconds_warm_disk);
  j["build_seconds_warm_disk_max"] = opt(r.build_seconds_warm_disk_max);
  j["build_seconds_warm_memory"] = opt(r.build_seconds_warm_memory);
  j["first_dispatch_seconds_cold"] = opt(r.first_dispatch_seconds_cold);
  j["first_dispatch_seconds_warm_disk"] = opt(r.first_dispatch_seconds_warm_disk);
  auto frames = [](const std::optional<double>& v) {
    if (v && std::isinf(*v) && *v > 0) return Json("never");
    return opt(v);
  };
  j["break_even_frames"] = frames(r.break_even_frames);
  j["break_even_frames_warm_disk"] = frames(r.break_even_frames_warm_disk);
  j["speedup_vs_generic"] = opt(r.speedup_vs_generic);
  return j;
}

std::string csv_field(const Json& v) {
  if (v.is_null()) return "";
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string fmt_opt(const char* f, const std::optional<double>& v) {
  return v && std::isfinite(*v) ? fmt(f, *v) : "-";
}

// Peers in the order they appear, the columns of the speed-up table and of the CSV.
std::vector<std::string> peer_names(const std::vector<Result>& results) {
  std::vector<std::string> names;
  for (const Result& r : results)
    if (r.kind == "peer" && r.sample_lights_per_s) names.push_back(r.name);
  return names;
}

void pad(std::ostream& os, const std::string& s, std::size_t width, bool left = false) {
  if (left) os << std::left;
  os << std::setw(static_cast<int>(width)) << s << std::right;
}

}  // namespace

Json to_json(const RunInfo& info, const std::vector<Result>& results) {
  Json doc = info.header;
  Json targets = Json::array();
  for (const Target& t : info.targets) {
    Json j;
    j["name"] = t.name;
    j["description"] = t.description;
    j["value"] = opt(t.value);
    j["threshold"] = t.threshold;
    j["unit"] = t.unit;
    j["met"] = t.met ? Json(*t.met) : Json(nullptr);
    if (t.comparison != ">=") j["comparison"] = t.comparison;
    targets.push_back(j);
  }
  doc["targets"] = targets;
  Json rows = Json::array();
  const bool families = has_families(results);
  for (const Result& r : results) {
    Json j = flat_row(r, families);
    Json s = Json::object();
    for (const auto& [peer, ratio] : r.speedup_vs) s[peer] = opt(ratio);
    j["speedup_vs"] = r.sample_lights_per_s ? s : Json(nullptr);
    j["notes"] = r.notes;
    j["error"] = r.error.empty() ? Json(nullptr) : Json(r.error);
    rows.push_back(j);
  }
  doc["results"] = rows;
  return doc;
}

void print_csv(std::ostream& os, const std::vector<Result>& results) {
  const std::vector<std::string> peers = peer_names(results);
  const bool families = has_families(results);
  const Json keys = flat_row(Result{}, families);
  std::vector<std::string> header;
  for (const auto& item : keys.items()) header.push_back(item.key());
  for (const auto& p : peers) header.push_back("speedup_vs:" + p);
  header.push_back("notes");
  header.push_back("error");
  for (std::size_t i = 0; i < header.size(); ++i) os << (i ? "," : "") << csv_field(header[i]);
  os << "\n";
  for (const Result& r : results) {
    const Json row = flat_row(r, families);
    bool first = true;
    for (const auto& item : row.items()) {
      os << (first ? "" : ",") << csv_field(item.value());
      first = false;
    }
    for (const auto& p : peers) {
      auto it = r.speedup_vs.find(p);
      os << "," << (it == r.speedup_vs.end() ? "" : csv_field(Json(it->second)));
    }
    os << "," << csv_field(Json(join(r.notes, "; "))) << "," << csv_field(Json(r.error)) << "\n";
  }
}

void print_table(std::ostream& os, const RunInfo& info, const std::vector<Result>& results) {
  const Json& h = info.header;
  os << "clshade-bench\n";
  os << "  device:    " << h["device"]["description"].get<std::string>() << "\n";
  os << "  driver:    " << h["driver"].get<std::string>() << "\n";
  os << "  cpu:       " << h["cpu_model"].get<std::string>() << "\n";
  os << "  command:   " << h["command_line"].get<std::string>() << "\n";
  os << "  work:      " << h["samples"].get<std::size_t>() << " samples x "
     << h["light_count"].get<unsigned>() << " lights (" << h["light_mix"].get<std::string>()
     << "), " << h["specular_model"].get<std::string>() << ", shininess "
     << h["shininess"].get<double>() << "\n";
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over all rows; median [min, max];\n"
     << "             kernel = OpenCL event time (host peers: wall time)\n";
  os << "  flops:     " << fmt("%.1f", h["flops_per_sample_light"].get<double>())
     << " per sample-light + " << fmt("%.0f", h["flops_per_sample"].get<double>())
     << " per sample (see --help)\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs)\n";
  os << "  reference: double, " << h["reference_threads"].get<int>() << " threads, "
     << fmt("%.2f", h["reference_seconds"].get<double>()) << " s for the full set\n\n";

  const std::vector<std::size_t> w = {40, 8, 7, 8, 6, 24, 9, 12, 9, 9, 9, 5, 6};
  const std::vector<std::string> head = {
      "name",   "G s-l/s",     "GB/s",    "GFLOP/s", "%roof",     "kernel ms med [min,max]",
      "e2e ms", "build c/w s", "max abs", "max rel", "p99.9 abs", "8bit",
      "nonfin"};
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i) os << ' ';
    pad(os, head[i], w[i], i == 0);
  }
  os << "\n";
  for (const Result& r : results) {
    std::vector<std::string> c(head.size(), "-");
    c[0] = r.name;
    if (!r.error.empty()) {
      pad(os, r.name, w[0], true);
      os << " failed: " << r.error << "\n";
      continue;
    }
    if (r.sample_lights_per_s) c[1] = fmt("%.3f", *r.sample_lights_per_s * 1e-9);
    c[2] = fmt_opt("%.1f", r.gbytes_per_s);
    c[3] = fmt_opt("%.1f", r.gflops_per_s);
    c[4] = fmt_opt("%.1f", r.percent_of_roofline);
    if (r.kernel) {
      const int digits = r.kernel->median < 0.01 ? 2 : r.kernel->median < 1 ? 1 : 0;
      const std::string f = "%." + std::to_string(digits) + "f";
      c[5] = fmt(f.c_str(), r.kernel->median * 1e3) + " [" + fmt(f.c_str(), r.kernel->min * 1e3) +
             "," + fmt(f.c_str(), r.kernel->max * 1e3) + "]";
    }
    if (r.end_to_end) c[6] = fmt("%.1f", r.end_to_end->median * 1e3);
    if (r.build_seconds_cold)
      c[7] = fmt("%.2f", *r.build_seconds_cold) + "/" + fmt_opt("%.2f", r.build_seconds_warm);
    if (r.accuracy) {
      c[8] = fmt("%.2e", r.accuracy->max_abs);
      c[9] = fmt("%.2e", r.accuracy->max_rel);
      c[10] = fmt("%.2e", r.accuracy->p999_abs);
      c[11] = std::to_string(r.accuracy->max_8bit_diff);
      c[12] = std::to_string(r.accuracy->nonfinite);
    }
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (i) os << ' ';
      pad(os, c[i], w[i], i == 0);
    }
    os << "\n";
  }

  const std::vector<std::string> peers = peer_names(results);
  if (!peers.empty()) {
    os << "\nspeed-up (sample-lights/s ratio) over each peer:\n";
    for (std::size_t p = 0; p < peers.size(); ++p) os << "  [" << p + 1 << "] " << peers[p] << "\n";
    pad(os, "", 40);
    for (std::size_t p = 0; p < peers.size(); ++p) pad(os, "[" + std::to_string(p + 1) + "]", 10);
    os << "\n";
    for (const Result& r : results) {
      if (r.kind == "roofline" || !r.sample_lights_per_s) continue;
      pad(os, r.name, 40, true);
      for (const auto& p : peers) {
        auto it = r.speedup_vs.find(p);
        pad(os, it == r.speedup_vs.end() ? "-" : fmt("%.2fx", it->second), 10);
      }
      os << "\n";
    }
  }

  if (!info.targets.empty()) {
    os << "\ntargets:\n";
    for (const Target& t : info.targets) {
      const std::string verdict = !t.met ? "not measured" : *t.met ? "met" : "NOT MET";
      os << "  " << std::left << std::setw(74) << t.description << std::right << " "
         << std::setw(10) << fmt_opt("%.3g", t.value) << " " << t.unit << "  " << verdict << "\n";
    }
  }

  bool any_note = false;
  for (const Result& r : results) {
    if (r.notes.empty()) continue;
    if (!any_note) os << "\nnotes:\n";
    any_note = true;
    os << "  " << r.name << ": " << join(r.notes, "; ") << "\n";
  }
}

void print_specialisation_table(std::ostream& os, const RunInfo& info,
                                const std::vector<Result>& results) {
  const Json& h = info.header;
  os << "clshade-bench --specialisation\n";
  os << "  device:    " << h["device"]["description"].get<std::string>() << "\n";
  os << "  driver:    " << h["driver"].get<std::string>() << "\n";
  os << "  cpu:       " << h["cpu_model"].get<std::string>() << "\n";
  os << "  command:   " << h["command_line"].get<std::string>() << "\n";
  os << "  work:      " << h["samples"].get<std::size_t>()
     << " samples per frame, the same samples for every family\n";
  for (const Json& f : h["families"]) {
    os << "    " << std::left << std::setw(20) << f["name"].get<std::string>() << std::right << " "
       << f["description"].get<std::string>() << "\n";
  }
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over all rows; kernel = median OpenCL event time\n";
  os << "  builds:    cold = build_nonce build (+ the first dispatch's extra), disk = load from\n"
     << "             the on-disk cache into a fresh Context (+ first dispatch), memory = a\n"
     << "             Shader::prepare hitting the Context's programs\n";
  os << "  cache:     " << h["cache_dir"].get<std::string>() << " (this run only)\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs; the machine may be shared)\n\n";

  const std::vector<std::size_t> w = {20, 12, 11, 8, 6, 6, 23, 9, 13, 14, 7, 15, 9, 6};
  const std::vector<std::string> head = {"family/scene",
                                         "mode",
                                         "kernel",
                                         "G s-l/s",
                                         "GB/s",
                                         "%roof",
                                         "kernel ms med [min,max]",
                                         "x generic",
                                         "cold s (+1st)",
                                         "disk ms (+1st)",
                                         "mem us",
                                         "break-even c/d",
                                         "max rel",
                                         "nonfin"};
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i) os << ' ';
    pad(os, head[i], w[i], i <= 2);
  }
  os << "\n";
  auto frames = [](const std::optional<double>& v) -> std::string {
    if (!v) return "-";
    if (std::isinf(*v)) return "never";
    return fmt(*v < 10 ? "%.1f" : "%.0f", *v);
  };
  std::string last_family;
  std::vector<const Result*> ceilings;
  for (const Result& r : results) {
    if (r.kind == "roofline") {
      ceilings.push_back(&r);
      continue;
    }
    if (r.family != last_family && !last_family.empty()) os << "\n";
    last_family = r.family;
    std::vector<std::string> c(head.size(), "-");
    c[0] = r.scene;
    c[1] = r.precision;
    c[2] = r.specialised ? (*r.specialised ? "specialised" : "generic") : "-";
    if (!r.error.empty()) {
      for (std::size_t i = 0; i < 3; ++i) {
        if (i) os << ' ';
        pad(os, c[i], w[i], true);
      }
      os << " failed: " << r.error << "\n";
      continue;
    }
    if (r.sample_lights_per_s) c[3] = fmt("%.3f", *r.sample_lights_per_s * 1e-9);
    c[4] = fmt_opt("%.1f", r.gbytes_per_s);
    c[5] = fmt_opt("%.0f", r.percent_of_roofline);
    if (r.kernel) {
      const int digits = r.kernel->median < 0.01 ? 2 : r.kernel->median < 1 ? 1 : 0;
      const std::string f = "%." + std::to_string(digits) + "f";
      c[6] = fmt(f.c_str(), r.kernel->median * 1e3) + " [" + fmt(f.c_str(), r.kernel->min * 1e3) +
             "," + fmt(f.c_str(), r.kernel->max * 1e3) + "]";
    }
    c[7] = r.speedup_vs_generic ? fmt("%.2fx", *r.speedup_vs_generic) : "-";
    if (r.build_seconds_cold)
      c[8] = fmt("%.2f", *r.build_seconds_cold) + " (+" +
             fmt_opt("%.2f", r.first_dispatch_seconds_cold) + ")";
    if (r.build_seconds_warm_disk)
      c[9] = fmt("%.1f", *r.build_seconds_warm_disk * 1e3) + " (+" +
             (r.first_dispatch_seconds_warm_disk
                  ? fmt("%.1f", *r.first_dispatch_seconds_warm_disk * 1e3)
                  : std::string("-")) +
             ")";
    if (r.build_seconds_warm_memory) c[10] = fmt("%.1f", *r.build_seconds_warm_memory * 1e6);
    if (r.break_even_frames)
      c[11] = frames(r.break_even_frames) + " / " + frames(r.break_even_frames_warm_disk);
    if (r.accuracy) {
      c[12] = fmt("%.2e", r.accuracy->max_rel);
      c[13] = std::to_string(r.accuracy->nonfinite);
    }
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (i) os << ' ';
      pad(os, c[i], w[i], i <= 2);
    }
    os << "\n";
  }
  if (!ceilings.empty()) {
    os << "\nceilings, measured in the same rounds (%roof is against these):\n";
    for (const Result* r : ceilings) {
      os << "  ";
      pad(os, r->name, 44, true);
      if (!r->error.empty())
        os << " failed: " << r->error;
      else if (r->gflops_per_s)
        os << " " << fmt("%.1f", *r->gflops_per_s) << " GFLOP/s";
      else if (r->gbytes_per_s)
        os << " " << fmt("%.2f", *r->gbytes_per_s) << " GB/s";
      os << "\n";
    }
  }
  os << "\n  x generic: kernel-time ratio, generic / specialised, on the same scene;\n"
        "  break-even c/d: frames until the specialised kernel's saving pays for its cold\n"
        "  build (c) or its disk load (d), first dispatch included\n";

  if (!info.targets.empty()) {
    os << "\ntargets:\n";
    for (const Target& t : info.targets) {
      const std::string verdict = !t.met ? "not measured" : *t.met ? "met" : "NOT MET";
      os << "  " << std::left << std::setw(74) << t.description << std::right << " "
         << std::setw(10) << fmt_opt("%.3g", t.value) << " " << t.unit << "  " << verdict << "\n";
    }
  }
  bool any_note = false;
  for (const Result& r : results) {
    if (r.notes.empty()) continue;
    if (!any_note) os << "\nnotes:\n";
    any_note = true;
    os << "  " << r.name << ": " << join(r.notes, "; ") << "\n";
  }
}

}  // namespace clshade::bench
