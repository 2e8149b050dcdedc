// A binary snapshot of a Scene (and the Settings it was rendered with), so benchmarks can replay
// an exported Blender scene on a machine without Blender (the GPU server).
#pragma once
#include <istream>
#include <string>

#include "scene.h"

namespace vct {
void save_scene(const std::string& path, const Scene& scene, const Settings& settings);
// Throws std::runtime_error on a missing, truncated, corrupt or foreign file (and
// std::invalid_argument where a value is out of range): never anything worse (fuzzed,
// native/tools/fuzz_scene_io.cpp).
void load_scene(const std::string& path, Scene& scene, Settings& settings);
// The same from a stream (seekable); `name` is what the messages call it.
void load_scene(std::istream& in, const std::string& name, Scene& scene, Settings& settings);
}  // namespace vct
