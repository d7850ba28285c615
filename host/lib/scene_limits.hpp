// Limits shared by the scene validation (scene.cpp) and the JSON loader (scene_json.cpp), which
// checks them while parsing, before the scene is built.
#pragma once

#include <cstddef>

namespace clshade {

// Every sample evaluates every light, so past this a scene is not one anybody can shade; the
// bound also keeps a hostile file from making the loader build millions of lights.
inline constexpr std::size_t kMaxLights = 65536;

// Scene::from_json_file reads at most this many bytes: a scene at the light limit, written out
// with long names, is a few tens of MiB, while a path such as /dev/zero or a pipe that never ends
// would otherwise be read until memory runs out.
inline constexpr std::size_t kMaxSceneFileBytes = std::size_t{256} << 20;

}  // namespace clshade
