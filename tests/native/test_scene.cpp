// Unit tests of the scene model (native/src/scene.h).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "scene.h"

using namespace vct;

// A Material added to a Scene, and a Scene copied on write while a render holds it, copy their
// textures: the texels must be shared, not copied (a 16k RGBA8 texture is 1 GiB each time).
TEST(SceneModel, CopiesOfATextureShareItsTexels) {
  Texture t;
  t.width = 4;
  t.height = 2;
  t.bytes = std::vector<uint8_t>(4 * 2 * 4, 7);
  Material m;
  m.base_color = t;
  Scene s;
  s.materials.push_back(m);
  const Scene copy = s;
  EXPECT_EQ(copy.materials[0].base_color.bytes.data(), t.bytes.data());
  EXPECT_EQ(copy.materials[0].base_color.bytes.size(), 32u);
  EXPECT_TRUE(copy.materials[0].base_color.is_bytes());
  EXPECT_TRUE(copy.materials[0].base_color.rgba.empty());
}

TEST(SceneModel, ReplacingTexelsLeavesEarlierCopiesAsTheyWere) {
  Texture t;
  t.width = t.height = 1;
  t.rgba = std::vector<float>{0.25f, 0.5f, 0.75f, 1.0f};
  const Texture before = t;
  t.rgba = std::vector<float>{1.0f, 1.0f, 1.0f, 1.0f};
  EXPECT_EQ(before.rgba[0], 0.25f);
  EXPECT_EQ(t.rgba[0], 1.0f);
  t.rgba = std::vector<float>{};
  EXPECT_TRUE(t.rgba.empty());
  EXPECT_EQ(before.rgba.size(), 4u);
}
