// The JSON writer: the run's header, its targets and one object per row, whose keys the CSV
// shares (flat_row).
#include <cmath>

#include "report.hpp"
#include "report_format.hpp"

namespace clshade::bench {

using report_detail::flat_row;
using report_detail::Json;
using report_detail::key_groups;
using report_detail::KeyGroups;

namespace {

Json opt(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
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

}  // namespace

namespace report_detail {

KeyGroups key_groups(const std::vector<Result>& results) {
  KeyGroups k;
  for (const Result& r : results) {
    k.families = k.families || !r.family.empty();
    k.culling = k.culling || r.cull.has_value();
    k.study = k.study || (r.cull && !r.cull->part.empty());
  }
  return k;
}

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
  j["build_seconds_cold_compile"] = opt(r.build_seconds_cold_compile);
  j["build_seconds_cold_first_launch"] = opt(r.build_seconds_cold_first_launch);
  j["first_dispatch_seconds_warm_disk"] = opt(r.first_dispatch_seconds_warm_disk);
  auto frames = [](const std::optional<double>& v) {
    if (v && std::isinf(*v) && *v > 0) return Json("never");
    return opt(v);
  };
  j["break_even_frames"] = frames(r.break_even_frames);
  j["break_even_frames_warm_disk"] = frames(r.break_even_frames_warm_disk);
  j["break_even_frames_floor"] = frames(r.break_even_frames_floor);
  j["speedup_vs_generic"] = opt(r.speedup_vs_generic);
  const Result::Tiering* t = r.tiering ? &*r.tiering : nullptr;
  j["tiering_first_result_seconds"] = t ? Json(t->first_result_seconds) : Json(nullptr);
  j["tiering_seconds_to_specialised"] = t ? Json(t->seconds_to_specialised) : Json(nullptr);
  j["tiering_generic_frames"] = t ? Json(t->generic_frames) : Json(nullptr);
  j["tiering_generic_frame_seconds"] = t ? opt(t->generic_frame_seconds) : Json(nullptr);
  j["tiering_specialised_frame_seconds"] = t ? Json(t->specialised_frame_seconds) : Json(nullptr);
  j["tiering_slowest_frame_ratio"] = t ? Json(t->slowest_frame_ratio) : Json(nullptr);
  j["tiering_swap_frame_seconds"] = t ? Json(t->swap_frame_seconds) : Json(nullptr);
  j["tiering_median_frame_vs_generic_row"] =
      t ? opt(t->median_frame_vs_generic_row) : Json(nullptr);
  j["tiering_slowest_frame_vs_generic_row"] =
      t ? opt(t->slowest_frame_vs_generic_row) : Json(nullptr);
  j["tiering_idle_frames"] = t ? Json(t->idle_frames) : Json(nullptr);
  j["tiering_idle_frame_seconds"] = t ? opt(t->idle_frame_seconds) : Json(nullptr);
  j["tiering_idle_slowest_ratio"] = t ? opt(t->idle_slowest_ratio) : Json(nullptr);
  j["tiering_median_frame_vs_idle"] = t ? opt(t->median_frame_vs_idle) : Json(nullptr);
  j["tiering_slowest_frame_vs_idle"] = t ? opt(t->slowest_frame_vs_idle) : Json(nullptr);
  j["break_even_frames_tiered"] = t ? frames(t->break_even_frames) : Json(nullptr);
  j["break_even_frames_tiered_vs_idle"] = t ? frames(t->break_even_frames_vs_idle) : Json(nullptr);
  j["tiering_builder"] = t ? Json(t->builder) : Json(nullptr);
  return j;
}

}  // namespace report_detail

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

}  // namespace clshade::bench
