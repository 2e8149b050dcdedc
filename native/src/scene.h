// The renderer's scene model: plain data, filled by the Python module, validated before upload.
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vct {

// Texels shared by every copy of a texture: a Material added to a Scene, a Scene copied on write
// while a render holds it. A 16k RGBA8 texture is 1 GiB; each copy of it was another GiB
// (docs/performance.md "Large textures"). Read-only once made: assigning a vector replaces the
// whole buffer (copies made before keep the old one).
template <class T>
class SharedTexels {
 public:
  SharedTexels() = default;
  SharedTexels(std::vector<T> v)  // NOLINT(google-explicit-constructor): assigned from vectors
      : p_(v.empty() ? nullptr : std::make_shared<const std::vector<T>>(std::move(v))) {}
  const std::vector<T>& vector() const { return p_ ? *p_ : none(); }
  const T* data() const { return vector().data(); }
  size_t size() const { return vector().size(); }
  bool empty() const { return vector().empty(); }
  const T& operator[](size_t i) const { return vector()[i]; }
  auto begin() const { return vector().begin(); }
  auto end() const { return vector().end(); }

 private:
  static const std::vector<T>& none() {
    static const std::vector<T> empty;
    return empty;
  }
  std::shared_ptr<const std::vector<T>> p_;
};

// One of `bytes` (8-bit images: uploaded as they are, RGBA8 or sRGB8_A8) or `rgba` (float
// images: RGBA16F) holds the texels, RGBA, row 0 = bottom.
struct Texture {
  int width = 0, height = 0;
  SharedTexels<float> rgba;     // linear (or sRGB-encoded when srgb)
  SharedTexels<uint8_t> bytes;  // 0..255, sRGB-encoded when srgb
  bool srgb = false;
  bool empty() const { return width == 0 || height == 0; }
  bool is_bytes() const { return !bytes.empty(); }
};

struct Material {
  glm::vec3 kd{0.8f};
  glm::vec3 ks{1.0f};
  float ns = 32.0f;
  float f0 = 0.04f;
  glm::vec3 emission{0.0f};
  Texture base_color;
  Texture specular;
  Texture normal_map;
  float normal_strength = 1.0f;
  // Per-texel roughness, metallic and alpha (docs/mapping.md "Textured inputs"): R roughness
  // (replaces ns: Phong exponent of that roughness), G metallic (kd is then the base colour and ks
  // the dielectric specular colour, mixed per texel; f0 the dielectric F0), A alpha (times
  // `alpha`). `params_channels` tells which channels the texture holds (kParam* bits).
  Texture params;
  int params_channels = 0;
  float alpha = 1.0f;             // constant alpha (times the texture's A where it holds alpha)
  float alpha_threshold = -1.0f;  // < 0: opaque; else what has alpha below it is cut out
  // UV transform of every texture of the material (Mapping node): uv' = (dot(uv_u, (u, v, 1)),
  // dot(uv_v, (u, v, 1))).
  glm::vec3 uv_u{1.0f, 0.0f, 0.0f};
  glm::vec3 uv_v{0.0f, 1.0f, 0.0f};
  static constexpr int kParamRoughness = 1, kParamMetallic = 2, kParamAlpha = 4;
};

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;  // empty or one per vertex
  std::vector<glm::uvec3> triangles;
  std::vector<int32_t> material_ids;  // one per triangle, -1 = default material
  // Unique per content (Scene::next_revision): set when the mesh is added or replaced; the
  // renderer re-uploads a mesh whose revision differs from the one it uploaded.
  uint64_t revision = 0;
};

// One drawing of a mesh (object space) at an object-to-world matrix: a Blender object. Several
// instances may draw one mesh, which is uploaded once; a transform change re-uploads only the
// instances' matrix buffer (docs/native-api.md "Instances").
struct Instance {
  uint32_t mesh = 0;
  glm::mat4 transform{1.0f};  // object -> world
  bool visible = true;        // hidden instances are neither drawn nor counted in the bounds
};

// A spotlight, the one light type of the renderer (spec 5.3.3); Blender's lights map onto it.
struct Light {
  glm::vec3 position{0.0f};
  glm::vec3 direction{0.0f, 0.0f, -1.0f};
  glm::vec3 intensity{1.0f};  // W/sr (distant: W/m^2)
  float fov = 1.5707964f;     // full angle of the square shadow frustum
  float cone_cos = -2.0f;     // < -1: no cone; around profile_axis
  float cone_smooth = 0.0f;
  glm::vec3 profile_axis{0.0f, 0.0f, -1.0f};  // emission axis (cone and profile); = direction unless one of several frusta
  float profile_power = 0.0f;
  float radius = 0.0f;
  bool distant = false;
  float ortho_extent = 1.0f;
  bool cast_shadow = true;
  // The faces of a light that emits into several 90-degree frusta (point: a cube, area and wide
  // spot: a hemicube around the light's frame; addon/export/light.py) share one orthonormal
  // frame (columns: its x, y, z axes), and each face's direction is one of its six axes. A
  // direction belongs to the face of its dominant axis, ties to the lower axis, so the faces tile
  // the sphere without overlap or gap, also exactly on their seams. Zero: none given (a 90-degree
  // frustum along a world axis gets the world frame; any other frustum its own square).
  glm::mat3 frame{0.0f};
};

// The face of a multi-frustum light: +-(k + 1) for the direction +-frame axis k, 0 for a frustum
// bounded by its own square. `frame` gets the frame used (the world's when none is given).
int light_face(const Light& light, glm::mat3& frame);

struct Camera {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};  // OpenGL convention (Blender's); row 2 is rebuilt for reversed Z
  float near_plane = 0.1f;
  float far_plane = 100.0f;
  bool ortho = false;
};

enum class ShadowFilter { None = 0, Pcf = 1, Pcss = 2 };
enum class DebugView {
  Full = 0, Direct = 1, Albedo = 2, Normal = 3, Depth = 4,
  AmbientOcclusion = 5, IndirectDiffuse = 6, IndirectSpecular = 7,
  VoxelOpacity = 8, VoxelEmittance = 9, VoxelNormal = 10
};
enum class EmittanceMode { Ldr = 0, Chdr = 1, Hdr = 2 };
enum class RasterMode { Off = 0, Software = 1, Hardware = 2 };

struct Settings {
  int shadow_map_size = 1024;
  ShadowFilter shadow_filter = ShadowFilter::Pcss;
  float pcss_light_size_scale = 1.0f;
  float shadow_bias_constant = 1.0f;  // shadow-map texels
  float shadow_bias_normal = 1.0f;    // shadow-map texels per unit of slope (shadow.vert)
  bool normal_mapping = true;
  DebugView debug_view = DebugView::Full;
  bool film_transparent = false;

  // Voxel cone tracing (spec 5.3.6).
  bool gi = true;                    // master switch: no voxel work at all when off
  int voxel_resolution = 64;         // voxels along the grid's longest axis, 16..512
  bool grid_override = false;        // use grid_min/grid_max instead of the scene bounds
  glm::vec3 grid_min{-1.0f}, grid_max{1.0f};
  // Animation (docs/gi.md "Placing the grid"). animation_grid: fit the voxel grid with room for
  // the scene to grow (the longest axis padded by 9 % of its length on each side) and remember
  // it; keep_grid (with animation_grid): reuse the remembered grid while the scene's bounds fit
  // in it and its voxels are at most 30 % coarser than a still's, so that an object moving the
  // bounds moves no voxel. Both off (stills, the viewport): every render fits its own grid, and
  // the same scene gives the same image whatever was rendered before.
  bool animation_grid = false;
  bool keep_grid = false;
  EmittanceMode emittance_mode = EmittanceMode::Chdr;
  RasterMode raster_mode = RasterMode::Software;
  // Voxelization LOD mesh (spec 5.2.1): the voxelization rasterizes the scene simplified
  // (meshoptimizer) while no surface moves by more than this many voxels; 0 = the full mesh.
  // G-buffer and shadows always use the full mesh.
  float voxel_lod_error = 0.25f;
  bool indirect_diffuse = true;
  bool indirect_specular = true;
  bool ambient_occlusion = true;     // darkens the sky light by cone-traced occlusion
  // The gather's cones start one voxel off the surface: what lies closer (a drape in front of a
  // wall, a step's riser) is found in the depth buffer instead (docs/gi.md "Near field").
  bool near_field_occlusion = true;
  int diffuse_cones = 9;             // 1, 5, 9 or 16
  int bounces = 3;                   // indirect bounces: 0 none, 1 the final gather, n > 1 adds n-1 bounce passes
  float step_scale = 0.5f;
  float opacity_threshold = 0.95f;
  float mip_bias = 0.0f;
  float max_distance = 1.0f;         // in units of the grid's longest extent
  float specular_aperture_max = 0.6f;  // widest indirect specular cone (rad), for Ns = 1
  float ao_distance_scale = 1.0f;    // AO weight falloff distance, in grid extents
  int voxel_debug_mip = 0;
  // Viewport: at most one bounce pass per frame (spec 5.3.6.11, Figure 5.24); the image converges
  // over the following frames. Final renders run every bounce before shading.
  bool progressive = false;
  // Final gather traced for one pixel in gi_subsample^2 and upsampled (1 = every pixel; 2, 4).
  int gi_subsample = 1;
  // ... but only while the sub-sampled gather keeps at least this many rows (the factor halves
  // until it does; 0: always). A sub-sampled gather blurs features a few pixels wide, whole walls
  // of a small image, and costs little there: the atrium at 192 x 108 moved by relMSE 0.0096 when
  // sub-sampled, at 1280 x 720 by 0.0005 (docs/accuracy.md).
  int gi_subsample_min_rows = 0;
  // The factor the gather uses at this image height.
  int effective_gi_subsample(int height) const {
    int s = gi_subsample;
    while (s > 1 && gi_subsample_min_rows > 0 && height / s < gi_subsample_min_rows) s /= 2;
    return s;
  }
  // Viewport: draw the profiler HUD (spec U2, U6) into the image before read-back.
  bool hud = false;
};

// World image lighting (docs/gi.md "Environment"): an equirectangular image in Blender's
// convention (image direction (x, y, z) at u = 1/2 - atan2(y, x) / 2pi, v = 1/2 + asin(z) / pi,
// row 0 = bottom), looked up along `rotation` * (world direction) — the World's Mapping node —
// and scaled by `strength` (the Background's). The camera background and the sky that escaping
// cones see; an empty image leaves both to Scene::world_color.
struct Environment {
  Texture image;             // float RGBA, linear (alpha unused)
  glm::mat3 rotation{1.0f};  // world direction -> image direction (need not be orthonormal)
  float strength = 1.0f;
  uint64_t revision = 0;     // bumped when the image changes: the renderer rebuilds its cube map
  bool empty() const { return image.empty(); }
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Mesh> meshes;         // object space
  std::vector<Instance> instances;  // what is drawn: meshes at their transforms
  std::vector<Light> lights;
  std::vector<std::string> light_names;  // per light (may be shorter), for messages; not saved
  glm::vec3 world_color{0.05f};
  Environment environment;  // the world's image, if any (lights, camera background)
  Camera camera;
  // Bumped on every geometry, transform or material change: what was drawn from the scene
  // (shadow maps, voxels, G-buffer) is redrawn. What is re-uploaded is decided finer: a mesh
  // whose Mesh::revision changed, the materials when material_revision changed, the instance
  // matrices when instance_revision changed.
  uint64_t revision = 0;
  uint64_t material_revision = 0;
  uint64_t instance_revision = 0;
  const uint64_t id = next_id();  // tells scenes apart (addresses get reused)
  static uint64_t next_id();
  static uint64_t next_revision();  // unique over all scenes (Mesh::revision)

  size_t triangle_count() const;  // over the visible instances
  // World bounds of the visible instances' vertices; false if the scene has no geometry.
  bool bounds(glm::vec3& lo, glm::vec3& hi) const;
};

// Throws std::invalid_argument with a message naming the offending item.
void validate(const Mesh& mesh, size_t material_count);
// A finite matrix that maps the mesh's bounding box to finite world positions.
void validate(const glm::mat4& transform, const Mesh& mesh);
// The normal matrix of an object-to-world matrix: the inverse transpose of its linear part, as
// the cofactor matrix times sign(det) (defined, not NaN, for a singular zero-scale matrix; a
// mirrored one keeps its normals pointing out of the surface's front side).
glm::mat3 normal_matrix(const glm::mat4& transform);
// The largest stretch of the matrix's linear part (its largest singular value).
float max_scale(const glm::mat4& transform);
void validate(const Light& light);
void validate(const Camera& camera);
void validate(const Settings& settings);

// Reversed-Z, zero-to-one projection (spec 5.3.2) from an OpenGL projection's x/y rows.
glm::mat4 reversed_z_projection(const glm::mat4& gl_projection, float near_plane, float far_plane,
                                bool ortho);
// A light's shadow frustum fitted to the scene bounds.
struct LightFrustum {
  glm::mat4 view_proj{1.0f};  // world -> shadow clip (reversed Z, zero-to-one)
  float near_plane = 0.0f, far_plane = 1.0f;  // depth range along the light's axis
  float half_size = 1.0f;  // tan(fov/2) (perspective) or the ortho half extent (distant)
};
LightFrustum light_frustum(const Light& light, const glm::vec3& lo, const glm::vec3& hi);

}  // namespace vct
