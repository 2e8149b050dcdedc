// A binary snapshot of a Scene (and the Settings it was rendered with), so benchmarks can replay
// an exported Blender scene on a machine without Blender (the GPU server).
#pragma once
#include <string>

#include "scene.h"

namespace vct {
void save_scene(const std::string& path, const Scene& scene, const Settings& settings);
// Throws std::runtime_error on a missing, truncated or foreign file.
void load_scene(const std::string& path, Scene& scene, Settings& settings);
}  // namespace vct
