// clshade-bench --specialisation's scene families: the scenes it specialises for, and the rows
// it measures on them.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "clshade/clshade.hpp"

namespace clshade::bench {

struct FamilyScene {
  std::string id;  // the scene's name in rows and tables
  std::string description;
  Scene scene;
  LightMix mix;
  bool specular;
  double shininess;
};

// The bench scene's lights and material, changed only where a family needs it: the same
// seeded placements keep the families comparable with the default workload.
std::vector<FamilyScene> family_scenes();

// A family's rows: one scene each, except that the shininess family puts the point-quadratic
// scene beside its non-integer twin. Its shininess-32 rows are measured again, as their own
// rows, so that the pair is compared within the same rounds and the repeat shows the noise.
// The no-lights family is the floor under the others: with one light, most of a frame is work
// that does not depend on the lights, which bounds what specialising them can save.
struct Case {
  std::string family;
  std::string label;
  std::size_t scene;
};

// The rows' scenes, as indices into family_scenes().
std::vector<Case> family_cases();

// The header's "families": each case's scene, lights and specialised defines.
nlohmann::ordered_json families_json(const std::vector<Case>& cases,
                                     const std::vector<FamilyScene>& scenes, const Shader& shader);

}  // namespace clshade::bench
