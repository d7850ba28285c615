// Scenes compiled into the library (scenes/*.json), so `clshade render` needs no files.
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/scene.hpp"
#include "clshade_scenes.hpp"

namespace clshade {
namespace {

std::string scene_name(const char* file_name) {
  std::string name = file_name;
  const std::string ext = ".json";
  if (name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0) {
    name.erase(name.size() - ext.size());
  }
  return name;
}

}  // namespace

std::vector<std::string> embedded_scene_names() {
  std::vector<std::string> names;
  for (const auto& file : embedded::clshade_scenes) names.push_back(scene_name(file.name));
  return names;
}

Scene embedded_scene(const std::string& name) {
  for (const auto& file : embedded::clshade_scenes) {
    if (scene_name(file.name) == name) {
      return Scene::from_json_string(file.text, "embedded scene '" + name + "'");
    }
  }
  std::string known;
  for (const std::string& n : embedded_scene_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown embedded scene '" + name + "'; known scenes: " + known);
}

}  // namespace clshade
