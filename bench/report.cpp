#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "machine.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

Json opt(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
}

// Which optional key groups a run's rows carry. Every row of a run carries the same keys (null
// where they do not apply, as in the peer and roofline rows), so that every CSV line has the
// header's columns: the family keys in a --specialisation run, the culling keys with
// --cull-threshold or --culling, and the study's own keys with --culling.
struct KeyGroups {
  bool families = false;
  bool culling = false;
  bool study = false;
};

KeyGroups key_groups(const std::vector<Result>& results) {
  KeyGroups k;
  for (const Result& r : results) {
    k.families = k.families || !r.family.empty();
    k.culling = k.culling || r.cull.has_value();
    k.study = k.study || (r.cull && !r.cull->part.empty());
  }
  return k;
}

void put_summary(Json& j, const std::string& prefix, const std::optional<Summary>& s) {
  j[prefix + "_median"] = s ? Json(s->median) : Json(nullptr);
  j[prefix + "_min"] = s ? Json(s->min) : Json(nullptr);
  j[prefix + "_max"] = s ? Json(s->max) : Json(nullptr);
}

void put_culling(Json& j, const Result& r, bool study) {
  const CullFigures* c = r.cull ? &*r.cull : nullptr;
  const CullDiff* d = c && c->diff ? &*c->diff : nullptr;
  j["cull_threshold"] = c ? Json(c->threshold) : Json(nullptr);
  j["kernel_sample_lights_per_s"] = c ? opt(c->kernel_sample_lights_per_s) : Json(nullptr);
  j["mean_lights_per_sample"] = c ? Json(c->mean_lights) : Json(nullptr);
  j["cull_bound"] = c ? Json(c->bound) : Json(nullptr);
  j["cull_tiles"] = c ? Json(c->tiles) : Json(nullptr);
  put_summary(j, "cull_seconds", c ? c->cull_seconds : std::nullopt);
  j["speedup_vs_unculled"] = c ? opt(c->speedup) : Json(nullptr);
  j["kernel_speedup_vs_unculled"] = c ? opt(c->kernel_speedup) : Json(nullptr);
  j["max_abs_diff_vs_unculled"] = d ? Json(d->max_abs_all) : Json(nullptr);
  j["max_abs_diff_vs_unculled_rgb"] =
      d ? Json::array({d->max_abs[0], d->max_abs[1], d->max_abs[2]}) : Json(nullptr);
  j["diff_allowance_ratio"] = d ? opt(d->allowance_ratio) : Json(nullptr);
  j["within_cull_allowance"] =
      d && d->allowance_ratio ? Json(d->over_allowance == 0 && d->nonfinite == 0) : Json(nullptr);
  j["mean_unculled_value"] = d ? Json(d->mean_unculled) : Json(nullptr);
  Json u;
  u["cull_threshold"] = nullptr;
  u["sample_lights_per_s"] = c ? opt(c->unculled_sample_lights_per_s) : Json(nullptr);
  u["kernel_sample_lights_per_s"] = c ? opt(c->unculled_kernel_sample_lights_per_s) : Json(nullptr);
  u["mean_lights_per_sample"] = c ? Json(c->unculled_mean_lights) : Json(nullptr);
  put_summary(u, "kernel_seconds", c ? c->unculled_kernel : std::nullopt);
  put_summary(u, "end_to_end_seconds", c ? c->unculled_end_to_end : std::nullopt);
  j["unculled"] = u;
  if (!study) return;
  j["part"] = c && !c->part.empty() ? Json(c->part) : Json(nullptr);
  j["light_set"] = c && !c->light_set.empty() ? Json(c->light_set) : Json(nullptr);
  j["light_count"] = c && c->light_count ? Json(c->light_count) : Json(nullptr);
  j["image"] = c && !c->image.empty() ? Json(c->image) : Json(nullptr);
  j["reached_lights_per_sample"] = c ? opt(c->reached_lights_per_sample) : Json(nullptr);
  j["speedup_vs_unculled_shaded_only"] = c ? opt(c->shaded_only_speedup) : Json(nullptr);
  Json so;
  so["sample_lights_per_s"] = c ? opt(c->shaded_only_sample_lights_per_s) : Json(nullptr);
  put_summary(so, "kernel_seconds", c ? c->shaded_only_kernel : std::nullopt);
  put_summary(so, "end_to_end_seconds", c ? c->shaded_only_end_to_end : std::nullopt);
  j["unculled_shaded_only"] = so;
}

// The rows' keys in order, shared by the JSON and the CSV.
Json flat_row(const Result& r, const KeyGroups& keys) {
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
  put_summary(j, "kernel_seconds", r.kernel);
  put_summary(j, "end_to_end_seconds", r.end_to_end);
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
  if (keys.culling) put_culling(j, r, keys.study);
  if (!keys.families) return j;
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
  const Result::Tiering* t = r.tiering ? &*r.tiering : nullptr;
  j["tiering_first_result_seconds"] = t ? Json(t->first_result_seconds) : Json(nullptr);
  j["tiering_seconds_to_specialised"] = t ? Json(t->seconds_to_specialised) : Json(nullptr);
  j["tiering_generic_frames"] = t ? Json(t->generic_frames) : Json(nullptr);
  j["tiering_generic_frame_seconds"] = t ? opt(t->generic_frame_seconds) : Json(nullptr);
  j["tiering_specialised_frame_seconds"] = t ? Json(t->specialised_frame_seconds) : Json(nullptr);
  j["tiering_slowest_frame_ratio"] = t ? Json(t->slowest_frame_ratio) : Json(nullptr);
  j["tiering_swap_frame_seconds"] = t ? Json(t->swap_frame_seconds) : Json(nullptr);
  j["break_even_frames_tiered"] = t ? frames(t->break_even_frames) : Json(nullptr);
  j["tiering_builder"] = t ? Json(t->builder) : Json(nullptr);
  return j;
}

// A row's columns for the CSV: nested objects (the unculled figures) become "key.subkey".
std::vector<std::pair<std::string, Json>> csv_columns(const Json& row) {
  std::vector<std::pair<std::string, Json>> out;
  for (const auto& item : row.items()) {
    if (item.value().is_object()) {
      for (const auto& sub : item.value().items())
        out.emplace_back(item.key() + "." + sub.key(), sub.value());
    } else {
      out.emplace_back(item.key(), item.value());
    }
  }
  return out;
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

void print_targets(std::ostream& os, const RunInfo& info) {
  if (info.targets.empty()) return;
  os << "\ntargets:\n";
  for (const Target& t : info.targets) {
    const std::string verdict = !t.met ? "not measured" : *t.met ? "met" : "NOT MET";
    os << "  " << std::left << std::setw(74) << t.description << std::right << " " << std::setw(10)
       << fmt_opt("%.3g", t.value) << " " << t.unit << "  " << verdict << "\n";
  }
}

void print_notes(std::ostream& os, const std::vector<Result>& results) {
  bool any_note = false;
  for (const Result& r : results) {
    if (r.notes.empty()) continue;
    if (!any_note) os << "\nnotes:\n";
    any_note = true;
    os << "  " << r.name << ": " << join(r.notes, "; ") << "\n";
  }
}

std::string ms(const std::optional<Summary>& s) {
  if (!s) return "-";
  const double v = s->median * 1e3;
  return fmt(v < 10 ? "%.2f" : v < 1000 ? "%.1f" : "%.0f", v);
}

// 1/256 rather than 0.00390625 for the powers of two the study uses.
std::string threshold_text(double t) {
  if (t == 0.0) return "0";
  int e = 0;
  if (std::frexp(t, &e) == 0.5 && e <= 0) return "1/" + fmt("%.0f", std::ldexp(1.0, 1 - e));
  return fmt("%.3g", t);
}

// One line per culled row: its rates against the unculled run of the same mode.
void print_cull_lines(std::ostream& os, const std::vector<const Result*>& rows, bool study) {
  const std::vector<std::size_t> w = {study ? 22u : 40u, 8, 8, 8, 9, 8, 8, 7, 9, 9, 9, 9, 9, 9, 6};
  const std::vector<std::string> head = {study ? "light set" : "name",
                                         "T",
                                         "G s-l/s",
                                         "unculled",
                                         "x uncull",
                                         "x kernel",
                                         "lights",
                                         "tiles",
                                         "bound",
                                         "cull ms",
                                         "ms",
                                         "uncull ms",
                                         "max diff",
                                         "/allow",
                                         "ok"};
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i) os << ' ';
    pad(os, head[i], w[i], i == 0);
  }
  os << "\n";
  std::string last_group;
  for (const Result* r : rows) {
    const CullFigures& c = *r->cull;
    const std::string group = c.light_set + std::to_string(c.light_count) + c.part;
    if (study && !last_group.empty() && group != last_group) os << "\n";
    last_group = group;
    std::vector<std::string> col(head.size(), "-");
    col[0] = study ? c.light_set + " " + std::to_string(c.light_count) : r->name;
    col[1] = threshold_text(c.threshold);
    if (r->sample_lights_per_s) col[2] = fmt("%.3f", *r->sample_lights_per_s * 1e-9);
    if (c.unculled_sample_lights_per_s)
      col[3] = fmt("%.3f", *c.unculled_sample_lights_per_s * 1e-9);
    col[4] = fmt_opt("%.2fx", c.speedup);
    col[5] = fmt_opt("%.2fx", c.kernel_speedup);
    col[6] = fmt(c.mean_lights < 100 ? "%.1f" : "%.0f", c.mean_lights);
    col[7] = std::to_string(c.tiles);
    col[8] = fmt("%.2e", c.bound);
    col[9] = ms(c.cull_seconds);
    col[10] = ms(r->end_to_end);
    col[11] = ms(c.unculled_end_to_end);
    if (c.diff) {
      col[12] = fmt("%.2e", c.diff->max_abs_all);
      col[13] = fmt_opt("%.3f", c.diff->allowance_ratio);
      if (c.diff->allowance_ratio)
        col[14] = c.diff->over_allowance == 0 && c.diff->nonfinite == 0 ? "yes" : "NO";
    }
    for (std::size_t i = 0; i < col.size(); ++i) {
      if (i) os << ' ';
      pad(os, col[i], w[i], i == 0);
    }
    os << "\n";
  }
}

void print_cull_legend(std::ostream& os) {
  os << "\n  G s-l/s: 10^9 x shaded samples x every light of the scene / median Shader::shade\n"
        "  time (tiling and light lists included), culled and unculled; x uncull: the ratio of\n"
        "  those times; x kernel: of the median kernel times; lights: ShadeStats::mean_lights;\n"
        "  bound: ShadeStats::cull_bound; cull ms: ShadeStats::cull_seconds (inside ms); max\n"
        "  diff: max |culled - unculled| over every channel; /allow: the largest of |culled -\n"
        "  unculled| / (T + the mode's bound, docs/NUMERICS.md), at most 1 when culling keeps\n"
        "  its promise (ok)\n";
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
  const KeyGroups keys = key_groups(results);
  for (const Result& r : results) {
    Json j = flat_row(r, keys);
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
  const KeyGroups keys = key_groups(results);
  std::vector<std::string> header;
  for (const auto& [key, value] : csv_columns(flat_row(Result{}, keys))) header.push_back(key);
  for (const auto& p : peers) header.push_back("speedup_vs:" + p);
  header.push_back("notes");
  header.push_back("error");
  for (std::size_t i = 0; i < header.size(); ++i) os << (i ? "," : "") << csv_field(header[i]);
  os << "\n";
  for (const Result& r : results) {
    bool first = true;
    for (const auto& [key, value] : csv_columns(flat_row(r, keys))) {
      os << (first ? "" : ",") << csv_field(value);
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

  std::vector<const Result*> culled;
  for (const Result& r : results)
    if (r.cull && r.error.empty()) culled.push_back(&r);
  if (!culled.empty()) {
    os << "\nculled at T = " << culled.front()->cull->threshold
       << " against unculled, in the same rounds (the culled rows' G s-l/s, here and above,\n"
          "are whole Shader::shade calls; GB/s above is kernel time; the peers are unculled):\n";
    print_cull_lines(os, culled, false);
    print_cull_legend(os);
  }

  print_targets(os, info);
  print_notes(os, results);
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
        "  build (c) or its disk load (d), first dispatch included, when a call waits for it\n";

  bool any_tiering = false;
  for (const Result& r : results) any_tiering |= r.tiering.has_value();
  if (any_tiering) {
    os << "\nwhen ready (generic kernel until the specialised one is built in the background):\n";
    const std::vector<std::string> th = {
        "scene",      "mode",     "first call ms", "to spec. s", "generic frames",
        "generic ms", "spec. ms", "slowest x",     "swap ms",    "break-even"};
    const std::vector<int> tw = {20, 8, 13, 10, 14, 10, 9, 9, 8, 10};
    for (std::size_t i = 0; i < th.size(); ++i) {
      if (i) os << ' ';
      pad(os, th[i], tw[i], i <= 1);
    }
    os << "\n";
    for (const Result& r : results) {
      if (!r.tiering) continue;
      const Result::Tiering& t = *r.tiering;
      const std::vector<std::string> c = {
          r.scene,
          r.precision,
          fmt("%.1f", t.first_result_seconds * 1e3),
          fmt("%.2f", t.seconds_to_specialised),
          std::to_string(t.generic_frames),
          t.generic_frame_seconds ? fmt("%.1f", *t.generic_frame_seconds * 1e3) : "-",
          fmt("%.1f", t.specialised_frame_seconds * 1e3),
          t.slowest_frame_ratio > 0 ? fmt("%.2f", t.slowest_frame_ratio) : "-",
          fmt("%.1f", t.swap_frame_seconds * 1e3),
          frames(t.break_even_frames)};
      for (std::size_t i = 0; i < c.size(); ++i) {
        if (i) os << ' ';
        pad(os, c[i], tw[i], i <= 1);
      }
      os << "\n";
    }
    os << "  first call: a 1024-sample call on a fresh Context, generic programs cached; frames:\n"
          "  the row's samples back to back, wall time; slowest x: the slowest generic frame\n"
          "  after the first over their median; break-even: frames until the saving pays for\n"
          "  the swap frame's extra time and the generic frames' slowdown\n";
  }

  print_targets(os, info);
  print_notes(os, results);
}

void print_culling_table(std::ostream& os, const RunInfo& info,
                         const std::vector<Result>& results) {
  const Json& h = info.header;
  os << "clshade-bench --culling\n";
  os << "  device:    " << h["device"]["description"].get<std::string>() << "\n";
  os << "  driver:    " << h["driver"].get<std::string>() << "\n";
  os << "  cpu:       " << h["cpu_model"].get<std::string>() << "\n";
  os << "  command:   " << h["command_line"].get<std::string>() << "\n";
  os << "  mode:      " << h["modes"][0].get<std::string>() << ", scene: the demo G-buffer with "
     << "scenes/default.json's materials, eye and ambient, generated lights\n";
  os << "  timing:    " << h["warmup"].get<int>() << " warm-up + " << h["repetitions"].get<int>()
     << " timed rounds, round-robin over each light set's unculled and culled runs\n";
  os << "  load:      " << fmt("%.2f", h["load_average_start"].get<double>()) << " at the start, "
     << fmt("%.2f", h["load_average_end"].get<double>()) << " at the end (1-minute average, "
     << h["cpu_threads"].get<unsigned>() << " CPUs; the machine may be shared)\n";
  for (const char* part : {"target", "table"}) {
    const Json& p = h[part];
    os << "\n" << part << ": " << p["description"].get<std::string>() << "\n";
    os << "  image " << p["image"].get<std::string>() << ", "
       << p["shaded_samples"].get<std::size_t>() << " shaded samples";
    if (p.contains("reached_lights_per_sample"))
      os << "; lights within range of a sample (distance test, every shaded sample): mean "
         << fmt("%.1f", p["reached_lights_per_sample"].get<double>()) << ", min "
         << p["reached_lights_min"].get<std::size_t>() << ", max "
         << p["reached_lights_max"].get<std::size_t>();
    os << "\n";
    std::vector<const Result*> rows;
    for (const Result& r : results) {
      if (!r.cull || r.cull->part != part) continue;
      if (!r.error.empty()) {
        os << "  " << r.name << " failed: " << r.error << "\n";
        continue;
      }
      rows.push_back(&r);
    }
    if (!rows.empty()) print_cull_lines(os, rows, true);
    for (const Result* r : rows) {
      const CullFigures& c = *r->cull;
      if (!c.shaded_only_speedup || !c.shaded_only_sample_lights_per_s) continue;
      os << "  unculled on the shaded samples alone (background removed before the call): "
         << ms(c.shaded_only_end_to_end) << " ms, "
         << fmt("%.3f", *c.shaded_only_sample_lights_per_s * 1e-9)
         << " G s-l/s; culled T = " << threshold_text(c.threshold) << " is "
         << fmt("%.2fx", *c.shaded_only_speedup) << " that\n";
    }
    if (std::string(part) == "target" && h.contains("list_build")) {
      const Json& lb = h["list_build"];
      os << "  light lists at T = 0, " << lb["tiles"].get<std::size_t>() << " tiles: host "
         << fmt("%.1f", lb["host_ms_median"].get<double>()) << " ms ("
         << lb["host_entries"].get<std::size_t>() << " entries), flat device kernel "
         << fmt("%.1f", lb["device_ms_median"].get<double>()) << " ms ("
         << lb["device_entries"].get<std::size_t>() << " entries)\n";
    }
  }
  print_cull_legend(os);
  print_targets(os, info);
  print_notes(os, results);
}

void derive_cull_rates(Result& r, std::size_t samples, unsigned lights) {
  if (!r.cull) return;
  CullFigures& c = *r.cull;
  const double work = static_cast<double>(samples) * lights;
  auto rate = [&](const std::optional<Summary>& t) -> std::optional<double> {
    if (!t || t->median <= 0.0 || lights == 0) return std::nullopt;
    return work / t->median;
  };
  r.sample_lights_per_s = rate(r.end_to_end);
  c.kernel_sample_lights_per_s = rate(r.kernel);
  c.unculled_sample_lights_per_s = rate(c.unculled_end_to_end);
  c.unculled_kernel_sample_lights_per_s = rate(c.unculled_kernel);
  if (r.end_to_end && c.unculled_end_to_end && r.end_to_end->median > 0)
    c.speedup = c.unculled_end_to_end->median / r.end_to_end->median;
  if (r.kernel && c.unculled_kernel && r.kernel->median > 0)
    c.kernel_speedup = c.unculled_kernel->median / r.kernel->median;
  c.shaded_only_sample_lights_per_s = rate(c.shaded_only_end_to_end);
  if (r.end_to_end && c.shaded_only_end_to_end && r.end_to_end->median > 0)
    c.shaded_only_speedup = c.shaded_only_end_to_end->median / r.end_to_end->median;
  r.gflops_per_s.reset();
  r.percent_of_roofline.reset();
}

void emit_run(std::ostream& os, RunInfo& info, const std::vector<Result>& results, bool json,
              bool csv, double run_seconds, double load_start, TablePrinter table) {
  nlohmann::ordered_json& h = info.header;
  h["run_seconds"] = run_seconds;
  h["load_average_start"] = load_start;
  h["load_average_end"] = load_average();
  if (json) {
    os << to_json(info, results).dump(2) << "\n";
  } else if (csv) {
    print_csv(os, results);
  } else {
    table(os, info, results);
    os << "\nrun time " << run_seconds << " s\n";
  }
}

}  // namespace clshade::bench
