// clshade-bench --specialisation's scene families: the bench scene, edited per family.
#include "specialisation_families.hpp"

#include <utility>

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

Scene edited(const Scene& base, void (*edit)(SceneDesc&)) {
  SceneDesc d = base.desc();
  edit(d);
  return Scene(std::move(d));
}

}  // namespace

std::vector<FamilyScene> family_scenes() {
  std::vector<FamilyScene> s;
  const LightMix directional{0, 0, 1}, points{8, 0, 0}, mixed{4, 4, 1};
  s.push_back({"directional-matte", "1 directional light, matte material (specular 0)",
               edited(make_bench_scene(directional, 32.0f, SpecularModel::Phong),
                      [](SceneDesc& d) {
                        d.materials[0].specular = Vec3{0.0f, 0.0f, 0.0f};
                      }),
               directional, false, 0.0});
  auto quadratic = [](SceneDesc& d) {
    for (Light& l : d.lights) l.attenuation = Vec3{0.0f, 0.0f, 1.0f};
  };
  s.push_back({"point-quadratic", "8 point lights, attenuation (0, 0, 1), Phong, shininess 32",
               edited(make_bench_scene(points, 32.0f, SpecularModel::Phong), quadratic), points,
               true, 32.0});
  s.push_back({"mixed-spots",
               "4 point lights (attenuation (1, 0.1, 0.01)), 4 spots with cones, 1 directional, "
               "Phong, shininess 32",
               make_bench_scene(mixed, 32.0f, SpecularModel::Phong), mixed, true, 32.0});
  s.push_back({"no-lights",
               "the directional-matte scene without its light: the per-sample work alone, "
               "what a frame costs before any light",
               edited(make_bench_scene(directional, 32.0f, SpecularModel::Phong),
                      [](SceneDesc& d) {
                        d.materials[0].specular = Vec3{0.0f, 0.0f, 0.0f};
                        d.lights.clear();
                      }),
               LightMix{0, 0, 0}, false, 0.0});
  s.push_back({"point-quadratic-31.5",
               "the point-quadratic scene with shininess 31.5 (not an integer)",
               edited(make_bench_scene(points, 31.5f, SpecularModel::Phong), quadratic), points,
               true, 31.5});
  return s;
}

std::vector<Case> family_cases() {
  return {{"directional-matte", "directional-matte", 0},
          {"point-quadratic", "point-quadratic", 1},
          {"mixed-spots", "mixed-spots", 2},
          {"integer-shininess", "shininess-32", 1},
          {"integer-shininess", "shininess-31.5", 4},
          {"no-lights", "no-lights", 3}};
}

Json families_json(const std::vector<Case>& cases, const std::vector<FamilyScene>& scenes,
                   const Shader& shader) {
  Json families = Json::array();
  for (const Case& c : cases) {
    const FamilyScene& fs = scenes[c.scene];
    Json f;
    f["family"] = c.family;
    f["name"] = c.label;
    f["description"] = fs.description;
    f["lights"] = {
        {"point", fs.mix.point}, {"spot", fs.mix.spot}, {"directional", fs.mix.directional}};
    f["light_count"] = fs.mix.total();
    f["specular"] = fs.specular;
    f["shininess"] = fs.specular ? Json(fs.shininess) : Json(nullptr);
    {
      const std::string options = shader.kernel_options(fs.scene);
      const std::size_t at = options.find(" -DCLSHADE_SPECIALISED");
      f["specialised_defines"] = at == std::string::npos ? "" : options.substr(at);
    }
    families.push_back(f);
  }
  return families;
}

}  // namespace clshade::bench
