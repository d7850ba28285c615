// Limits shared by the scene validation (scene.cpp) and the JSON loader (scene_json.cpp), which
// checks them while parsing, before the scene is built.
#pragma once

#include <cstddef>

namespace clshade {

// Every sample evaluates every light, so past this a scene is not one anybody can shade; the
// bound also keeps a hostile file from making the loader build millions of lights.
inline constexpr std::size_t kMaxLights = 65536;

}  // namespace clshade
