#include "scene_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <type_traits>

namespace vct {
namespace {
// 06: meshes in object space, then the instances (mesh index, object -> world matrix, visible)
// after the meshes; lights carry the frame shared by the faces of one light (Light::frame; the
// struct grew, so kLayout refuses older snapshots' lights); each material its params texture
// (roughness, metallic, alpha), its channels, alpha, alpha threshold and UV transform after its
// normal map. 04: the world's environment image after the lights. 03: textures hold bytes or
// floats (a format byte before the texels); 02 (floats only), 03 and 04 still read where their
// struct layouts match, each mesh one instance at the identity. (05 was three development
// formats, never on main.)
constexpr char kMagic[8] = {'V', 'C', 'T', 'S', 'C', 'N', '0', '6'};
constexpr char kMagic04[8] = {'V', 'C', 'T', 'S', 'C', 'N', '0', '4'};
constexpr char kMagic03[8] = {'V', 'C', 'T', 'S', 'C', 'N', '0', '3'};
constexpr char kMagic02[8] = {'V', 'C', 'T', 'S', 'C', 'N', '0', '2'};
// Structs are stored as raw bytes: their sizes tell a snapshot from another build apart.
constexpr uint32_t kLayout = sizeof(Settings) | (sizeof(Camera) << 12) | (sizeof(Light) << 22);

struct Writer {
  std::ofstream out;
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<uint64_t>(v.size());
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void texture(const Texture& t) {
    pod(t.width);
    pod(t.height);
    pod<uint8_t>(t.srgb);
    pod<uint8_t>(t.is_bytes());
    if (t.is_bytes())
      vec(t.bytes.vector());
    else
      vec(t.rgba.vector());
  }
};

// A bool or an enum read as raw bytes is only a value once checked: a corrupt byte would be
// undefined behaviour where it is used. Checked through a copy of its bytes.
template <class T>
void check_byte_range(const T& field, unsigned max, const std::string& path, const char* what) {
  static_assert(sizeof(T) == 1 || sizeof(T) == 4);
  uint32_t raw = 0;
  std::memcpy(&raw, &field, sizeof(T));
  if (raw > max) throw std::runtime_error(path + ": corrupt " + what);
}

struct Reader {
  std::istream& in;
  std::string path;
  uint64_t remaining = 0;  // bytes left in the stream: no count may promise more
  template <class T>
  T pod() {
    T v{};
    in.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in) throw std::runtime_error(path + ": truncated scene file");
    remaining -= std::min<uint64_t>(remaining, sizeof(T));
    return v;
  }
  // A count of elements of at least `min_bytes` each, bounded by what is left of the file.
  uint64_t count(uint64_t min_bytes) {
    auto n = pod<uint64_t>();
    if (n > remaining / std::max<uint64_t>(min_bytes, 1)) throw std::runtime_error(path + ": corrupt count");
    return n;
  }
  template <class T>
  void vec(std::vector<T>& v) {
    auto n = count(sizeof(T));
    v.resize(n);
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in) throw std::runtime_error(path + ": truncated scene file");
    remaining -= std::min<uint64_t>(remaining, n * sizeof(T));
  }
  int version = 6;
  void texture(Texture& t) {
    t.width = pod<int>();
    t.height = pod<int>();
    t.srgb = pod<uint8_t>() != 0;
    const bool is_bytes = version >= 3 && pod<uint8_t>() != 0;
    std::vector<uint8_t> bytes;
    std::vector<float> rgba;
    if (is_bytes)
      vec(bytes);
    else
      vec(rgba);
    const size_t n = is_bytes ? bytes.size() : rgba.size();
    t.bytes = std::move(bytes);
    t.rgba = std::move(rgba);
    if (t.width < 0 || t.height < 0 || n != static_cast<size_t>(t.width) * static_cast<size_t>(t.height) * 4 ||
        (is_bytes && n == 0 && !t.empty()))
      throw std::runtime_error(path + ": texture size mismatch");
  }
};
}  // namespace

void save_scene(const std::string& path, const Scene& s, const Settings& st) {
  Writer w{std::ofstream(path, std::ios::binary)};
  if (!w.out) throw std::runtime_error("cannot write " + path);
  w.out.write(kMagic, sizeof(kMagic));
  w.pod(kLayout);
  w.pod(st);
  w.pod(s.world_color);
  w.pod(s.camera);
  w.pod<uint64_t>(s.materials.size());
  for (const Material& m : s.materials) {
    w.pod(m.kd);
    w.pod(m.ks);
    w.pod(m.ns);
    w.pod(m.f0);
    w.pod(m.emission);
    w.pod(m.normal_strength);
    w.texture(m.base_color);
    w.texture(m.specular);
    w.texture(m.normal_map);
    w.texture(m.params);
    w.pod(m.params_channels);
    w.pod(m.alpha);
    w.pod(m.alpha_threshold);
    w.pod(m.uv_u);
    w.pod(m.uv_v);
  }
  w.pod<uint64_t>(s.meshes.size());
  for (const Mesh& m : s.meshes) {
    w.vec(m.positions);
    w.vec(m.normals);
    w.vec(m.uvs);
    w.vec(m.triangles);
    w.vec(m.material_ids);
  }
  w.pod<uint64_t>(s.instances.size());
  for (const Instance& i : s.instances) {
    w.pod(i.mesh);
    w.pod(i.transform);
    w.pod<uint8_t>(i.visible);
  }
  w.vec(s.lights);
  w.pod<uint8_t>(!s.environment.empty());
  if (!s.environment.empty()) {
    w.texture(s.environment.image);
    w.pod(s.environment.rotation);
    w.pod(s.environment.strength);
  }
  if (!w.out) throw std::runtime_error("error writing " + path);
}

void load_scene(const std::string& path, Scene& s, Settings& st) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  load_scene(in, path, s, st);
}

void load_scene(std::istream& in, const std::string& path, Scene& s, Settings& st) {
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (!in || size < 0) throw std::runtime_error(path + ": cannot read");
  Reader r{in, path, static_cast<uint64_t>(size)};
  char magic[8];
  r.in.read(magic, sizeof(magic));
  if (r.in && std::memcmp(magic, kMagic02, sizeof(magic)) == 0)
    r.version = 2;
  else if (r.in && std::memcmp(magic, kMagic03, sizeof(magic)) == 0)
    r.version = 3;
  else if (r.in && std::memcmp(magic, kMagic04, sizeof(magic)) == 0)
    r.version = 4;
  else if (!r.in || std::memcmp(magic, kMagic, sizeof(magic)) != 0)
    throw std::runtime_error(path + ": not a VCT scene file (or another version)");
  if (r.pod<uint32_t>() != kLayout)
    throw std::runtime_error(path + ": written by another build of VCT (struct layouts differ); export it again");
  st = r.pod<Settings>();
  for (bool Settings::*b : {&Settings::normal_mapping, &Settings::film_transparent, &Settings::gi,
                            &Settings::grid_override, &Settings::animation_grid, &Settings::keep_grid,
                            &Settings::indirect_diffuse, &Settings::indirect_specular,
                            &Settings::ambient_occlusion, &Settings::near_field_occlusion,
                            &Settings::progressive, &Settings::hud})
    check_byte_range(st.*b, 1, path, "settings flag");
  check_byte_range(st.shadow_filter, 2, path, "shadow filter");
  check_byte_range(st.debug_view, 10, path, "debug view");
  check_byte_range(st.emittance_mode, 2, path, "emittance mode");
  check_byte_range(st.raster_mode, 2, path, "raster mode");
  s.world_color = r.pod<glm::vec3>();
  s.camera = r.pod<Camera>();
  check_byte_range(s.camera.ortho, 1, path, "camera");
  // a material is at least its 12 floats and three empty textures (2 ints, 1-2 flag bytes, a count)
  s.materials.resize(r.count(12 * 4 + 3 * (8 + 1 + 8)));
  for (Material& m : s.materials) {
    m.kd = r.pod<glm::vec3>();
    m.ks = r.pod<glm::vec3>();
    m.ns = r.pod<float>();
    m.f0 = r.pod<float>();
    m.emission = r.pod<glm::vec3>();
    m.normal_strength = r.pod<float>();
    r.texture(m.base_color);
    r.texture(m.specular);
    r.texture(m.normal_map);
    if (r.version >= 6) {
      r.texture(m.params);
      m.params_channels = r.pod<int>();
      m.alpha = r.pod<float>();
      m.alpha_threshold = r.pod<float>();
      m.uv_u = r.pod<glm::vec3>();
      m.uv_v = r.pod<glm::vec3>();
      const float f[8] = {m.alpha, m.alpha_threshold, m.uv_u.x, m.uv_u.y, m.uv_u.z, m.uv_v.x, m.uv_v.y, m.uv_v.z};
      if (m.params_channels < 0 || m.params_channels > 7 ||
          !std::all_of(f, f + 8, [](float v) { return std::isfinite(v); }))
        throw std::runtime_error(path + ": corrupt material");
    }
  }
  s.meshes.resize(r.count(5 * 8));  // five array counts
  for (Mesh& m : s.meshes) {
    r.vec(m.positions);
    r.vec(m.normals);
    r.vec(m.uvs);
    r.vec(m.triangles);
    r.vec(m.material_ids);
    validate(m, s.materials.size());
    m.revision = Scene::next_revision();
  }
  s.instances.clear();
  if (r.version >= 6) {
    s.instances.resize(r.count(4 + 64 + 1));
    for (Instance& i : s.instances) {
      i.mesh = r.pod<uint32_t>();
      i.transform = r.pod<glm::mat4>();
      const uint8_t visible = r.pod<uint8_t>();
      check_byte_range(visible, 1, path, "instance flag");
      i.visible = visible != 0;
      if (i.mesh >= s.meshes.size()) throw std::runtime_error(path + ": corrupt instance (mesh index)");
      try {
        validate(i.transform, s.meshes[i.mesh]);
      } catch (const std::invalid_argument&) {
        throw std::runtime_error(path + ": corrupt instance (transform)");
      }
    }
  } else {
    for (size_t k = 0; k < s.meshes.size(); ++k) s.instances.push_back({static_cast<uint32_t>(k), glm::mat4(1.0f), true});
  }
  r.vec(s.lights);
  for (const Light& l : s.lights) {
    check_byte_range(l.distant, 1, path, "light");
    check_byte_range(l.cast_shadow, 1, path, "light");
    validate(l);
  }
  s.environment = Environment{};
  if (r.version >= 4) {
    const uint8_t present = r.pod<uint8_t>();
    check_byte_range(present, 1, path, "environment flag");
    if (present) {
      r.texture(s.environment.image);
      if (s.environment.image.empty() || s.environment.image.is_bytes())
        throw std::runtime_error(path + ": corrupt environment image");
      s.environment.rotation = r.pod<glm::mat3>();
      s.environment.strength = r.pod<float>();
      const float* m = &s.environment.rotation[0][0];
      if (!std::all_of(m, m + 9, [](float v) { return std::isfinite(v); }) ||
          !(s.environment.strength >= 0.0f && std::isfinite(s.environment.strength)))
        throw std::runtime_error(path + ": corrupt environment");
    }
  }
  ++s.environment.revision;
  validate(s.camera);
  validate(st);
  ++s.revision;
  ++s.material_revision;
  ++s.instance_revision;
}

}  // namespace vct
