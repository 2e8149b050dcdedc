// libFuzzer target for the snapshot loader (issue 10): whatever the bytes, load_scene returns a
// valid Scene or throws std::runtime_error / std::invalid_argument — no crash, no undefined
// behaviour (built with AddressSanitizer and UndefinedBehaviorSanitizer), no unbounded
// allocation. Built by -DVCT_FUZZ=ON with clang; run by scripts/sanitize-and-fuzz.sh in CI on a
// seed corpus of real snapshots.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  vct::Scene scene;
  vct::Settings settings;
  try {
    vct::load_scene(in, "fuzz input", scene, settings);
    glm::vec3 lo, hi;
    scene.bounds(lo, hi);  // a loaded scene is usable
    (void)scene.triangle_count();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
