#include "scene_io.h"

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <type_traits>

namespace vct {
namespace {
// 03: textures hold bytes or floats (a format byte before the texels); 02 (floats only) still reads.
constexpr char kMagic[8] = {'V', 'C', 'T', 'S', 'C', 'N', '0', '3'};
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
      vec(t.bytes);
    else
      vec(t.rgba);
  }
};

struct Reader {
  std::ifstream in;
  std::string path;
  template <class T>
  T pod() {
    T v{};
    in.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in) throw std::runtime_error(path + ": truncated scene file");
    return v;
  }
  template <class T>
  void vec(std::vector<T>& v) {
    auto n = pod<uint64_t>();
    if (n > (1ull << 34) / sizeof(T)) throw std::runtime_error(path + ": corrupt array size");
    v.resize(n);
    in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in) throw std::runtime_error(path + ": truncated scene file");
  }
  int version = 3;
  void texture(Texture& t) {
    t.width = pod<int>();
    t.height = pod<int>();
    t.srgb = pod<uint8_t>() != 0;
    const bool is_bytes = version >= 3 && pod<uint8_t>() != 0;
    if (is_bytes)
      vec(t.bytes);
    else
      vec(t.rgba);
    size_t n = is_bytes ? t.bytes.size() : t.rgba.size();
    if (n != static_cast<size_t>(t.width) * t.height * 4 || (is_bytes && n == 0 && !t.empty()))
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
  }
  w.pod<uint64_t>(s.meshes.size());
  for (const Mesh& m : s.meshes) {
    w.vec(m.positions);
    w.vec(m.normals);
    w.vec(m.uvs);
    w.vec(m.triangles);
    w.vec(m.material_ids);
  }
  w.vec(s.lights);
  if (!w.out) throw std::runtime_error("error writing " + path);
}

void load_scene(const std::string& path, Scene& s, Settings& st) {
  Reader r{std::ifstream(path, std::ios::binary), path};
  if (!r.in) throw std::runtime_error("cannot open " + path);
  char magic[8];
  r.in.read(magic, sizeof(magic));
  if (r.in && std::memcmp(magic, kMagic02, sizeof(magic)) == 0)
    r.version = 2;
  else if (!r.in || std::memcmp(magic, kMagic, sizeof(magic)) != 0)
    throw std::runtime_error(path + ": not a VCT scene file (or another version)");
  if (r.pod<uint32_t>() != kLayout)
    throw std::runtime_error(path + ": written by another build of VCT (struct layouts differ); export it again");
  st = r.pod<Settings>();
  s.world_color = r.pod<glm::vec3>();
  s.camera = r.pod<Camera>();
  s.materials.resize(r.pod<uint64_t>());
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
  }
  s.meshes.resize(r.pod<uint64_t>());
  for (Mesh& m : s.meshes) {
    r.vec(m.positions);
    r.vec(m.normals);
    r.vec(m.uvs);
    r.vec(m.triangles);
    r.vec(m.material_ids);
    validate(m, s.materials.size());
  }
  r.vec(s.lights);
  for (const Light& l : s.lights) validate(l);
  validate(s.camera);
  validate(st);
  ++s.revision;
}

}  // namespace vct
