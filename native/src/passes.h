// The frame's passes (spec Figure 5.2): shadow -> geometry -> deferred. Each is a small unit with
// declared inputs and outputs and one execute(); its GPU resources are created once and resized
// when the settings or the scene need it.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "compute_programs.h"
#include "gl_resources.h"
#include "interop.h"
#include "scene.h"
#include "shader_library.h"

namespace vct {

// The scene as uploaded to the GPU: each mesh in object space in its own vertex and index
// buffers, triangles grouped by material (one draw per material); a matrix buffer with one
// object-to-world (and normal) matrix per visible instance, applied by the vertex shaders
// (instance.glsl); material and light tables. sync() uploads only what changed since the last
// frame: a transform edit one small matrix buffer, a mesh edit that mesh.
struct GpuScene {
  struct DrawRange {
    uint32_t material = 0;
    uint32_t first_index = 0;
    uint32_t index_count = 0;
  };
  struct MaterialTextures {
    GlTexture base_color, specular, normal_map, params;
  };
  struct MeshCluster {  // object space: a box of nearby triangles and their area (grid fit)
    glm::vec3 lo, hi;
    float area;
  };
  struct GpuMesh {
    uint64_t revision = 0;  // Mesh::revision of what was uploaded
    std::vector<MeshCluster> clusters;
    GlVertexArray vao;
    GlBuffer vertices, indices;
    std::vector<DrawRange> draws;
    size_t triangles = 0;  // drawn (zero-area ones are skipped)
    size_t vertex_bytes = 0, index_bytes = 0;
    std::vector<float> cpu_vertices;               // position, normal, uv: the simplifier's input
    std::vector<std::vector<uint32_t>> buckets;    // full-mesh indices per material slot
    // The voxelization LOD mesh (spec 5.2.1), object space, built for the object-space error
    // bound lod_error (0: the full mesh is used; < 0: not built).
    float lod_error = -1.0f;
    GlVertexArray lod_vao;
    GlBuffer lod_vertices, lod_indices;
    std::vector<DrawRange> lod_draws;
    size_t lod_triangles = 0;
  };
  // What the last sync() uploaded (the render stats' mesh_uploads, uploaded_bytes, ...).
  struct Uploads {
    size_t meshes = 0;      // meshes (vertex + index buffers)
    size_t bytes = 0;       // all bytes sent: meshes, materials and textures, instance matrices
    size_t transforms = 0;  // instance matrices
    bool materials = false;
  };
  std::vector<GpuMesh> meshes;                  // per Scene::meshes
  std::vector<uint32_t> instance_mesh;          // mesh of each visible instance, buffer order
  std::vector<interop::GpuInstance> instances;  // their matrices
  GlBuffer instance_buffer;
  size_t instance_capacity = 0;
  std::vector<interop::GpuMaterial> materials;  // [0] is the default material (id -1)
  std::vector<MaterialTextures> textures;
  GlBuffer material_buffer;
  size_t material_capacity = 0;
  std::vector<interop::GpuLight> lights;
  GlBuffer light_buffer;
  size_t light_capacity = 0;
  glm::vec3 bounds_lo{0.0f}, bounds_hi{0.0f};
  // Where the voxel grid goes (docs/gi.md "Grid fit"): the bounds, unless the geometry falls
  // apart into clusters far apart; then the camera's cluster, and `outlier_area` (share of the
  // surface area left outside) and `outlier_distance` (m, the farthest of it) say so.
  glm::vec3 grid_lo{0.0f}, grid_hi{0.0f};
  float outlier_area = 0.0f, outlier_distance = 0.0f;
  bool has_geometry = false;
  size_t triangles = 0;        // drawn, over the visible instances
  size_t voxel_triangles = 0;  // of the voxelization LOD meshes, over the visible instances
  size_t vertex_bytes = 0, index_bytes = 0, texture_bytes = 0;
  uint64_t revision = ~0ull;
  uint64_t material_revision = ~0ull, instance_revision = ~0ull;
  uint64_t scene_id = 0;
  Uploads last_upload;

  // Uploads what changed since the last call (everything for another scene); returns whether
  // anything of the geometry, transforms or materials did.
  bool sync(const Scene& scene, const Settings& settings);
  void upload_lights(const Scene& scene, const Settings& settings);
  // Builds each visible mesh's voxelization LOD mesh for the world-space error bound
  // `max_error` (docs/gi.md "Voxelization LOD"): the mesh's object-space bound is max_error
  // over the largest scale of its instances (so no instance's surface moves by more than
  // max_error). A mesh keeps its LOD while the bound it needs is between the one it was built
  // for and twice that: a scale-up (finer bound needed) rebuilds it, a scale-down by more than
  // 2x too (the old LOD would be needlessly fine). 0: the full meshes.
  void prepare_voxel_lod(float max_error);
  // Per visible instance, one draw per material, of the full mesh or of the voxelization LOD
  // mesh; `lod_uniform` >= 0 receives whether the drawn mesh is a LOD mesh (face normals).
  // `alpha_tested`: all materials (< 0), only those without (0) or only those with an alpha
  // test (1).
  // `opaque_program` (non-zero) is used instead of the current program for the draws of
  // materials without an alpha test, the current one for the others, in the same draw order.
  // `cull` (non-null): a view-projection whose frustum sides (left, right, bottom, top; not near
  // or far: the shadow pass pushes vertices along their light ray) an instance's world box must
  // reach, else it is not drawn (VCT_FRUSTUM_CULL=0 draws every instance).
  void draw_all(bool bind_material_textures, GLint material_uniform, bool voxel_lod = false,
                GLint lod_uniform = -1, int alpha_tested = -1, GLuint opaque_program = 0,
                const glm::mat4* cull = nullptr) const;
  // Whether visible instance k's world box lies wholly outside one side of `view_proj`'s
  // frustum (false where its box is not known for its current matrix).
  bool instance_outside(size_t k, const glm::mat4& view_proj) const;
  // Instances draw_all skipped by culling since the renderer last read it (stats).
  mutable size_t instances_culled = 0;
  bool any_alpha_tested = false;

 private:
  static constexpr size_t kLodVertexFloats = 8;  // position, normal, uv
  void upload_materials(const Scene& scene);
  void upload_mesh(const Mesh& mesh, GpuMesh& g);
  void build_lod(GpuMesh& g, float object_error);
  void fit_bounds(const Scene& scene);
  float lod_world_error_ = -1.0f;  // the bound the LOD meshes were last prepared for
  struct InstanceFit {  // a visible instance's part of the bounds and the grid fit
    uint64_t mesh_revision = 0;
    glm::mat4 model{0.0f};
    glm::vec3 lo{0.0f}, hi{0.0f};
    std::vector<glm::vec3> cluster_lo, cluster_hi;
    std::vector<float> cluster_area;
  };
  std::vector<InstanceFit> fits_;  // per visible instance, from the last fit_bounds
  std::vector<float> instance_scale_;    // max_scale of each visible instance
  std::vector<uint8_t> instance_mirrored_;  // whether its determinant is negative
};

// Shadow maps within what the GPU can hold (issue 10): one array layer per shadowed frustum, at
// most max_layers (GL_MAX_ARRAY_TEXTURE_LAYERS) of them and at most budget_bytes of depth. Over
// the limits every map shrinks, halving down to min(requested, 256) texels (all layers of the
// array share one size), and then the lights that light the scene least lose their shadows, all
// frusta of a light (a point light's six) together.
struct ShadowBudget {
  int requested_size = 0;
  int size = 0;                     // edge of every map kept
  size_t requested_frusta = 0;      // shadowed frusta asked for
  size_t frusta = 0;                // kept
  size_t lights = 0;                // shadowed lights asked for (frusta grouped by light)
  int max_layers = 0;
  size_t budget_bytes = 0;
  std::vector<size_t> shadowless;          // frusta (light list indices) whose shadow was dropped
  std::vector<std::string> shadowless_lights;  // their lights' names, the least light first
  std::string warning;              // what changed, in a Blender user's words; empty if nothing
  static size_t layer_bytes(int size) { return static_cast<size_t>(size) * size * 4; }
  size_t bytes() const { return frusta * layer_bytes(size); }
  bool operator==(const ShadowBudget& o) const;
};
// `names`: the lights' names (Scene::light_names; missing or empty ones become "light #i");
// frusta with the same name and position are one light. lo/hi: the scene bounds, to rank lights
// by the irradiance they give its centre.
ShadowBudget plan_shadow_maps(const std::vector<interop::GpuLight>& lights,
                              const std::vector<std::string>& names, int requested_size,
                              int max_layers, size_t budget_bytes, const glm::vec3& lo,
                              const glm::vec3& hi);
// The plan applied to the uploaded light table: dropped frusta cast no shadow, layers renumbered
// densely, texel size of the planned map size; re-uploads the light buffer.
void apply_shadow_budget(GpuScene& scene, const ShadowBudget& plan);

class ShadowPass {
 public:
  explicit ShadowPass(const ShaderLibrary& shaders);
  // (Re)allocates `layers` maps of size^2 when they differ from the current ones. False, with
  // nothing allocated, when the GPU is out of memory for them (GL_OUT_OF_MEMORY).
  bool allocate(int size, int layers);
  // Output: one depth layer per light that casts a shadow (a 2D array; nothing when no light does).
  // A map is redrawn only when the geometry (scene_key) or that light's frustum or bias changed:
  // orbiting the viewport reuses them all, moving one light redraws one map, and a change of a
  // light's colour or power none. Returns whether it drew.
  bool execute(const GpuScene& scene, const Settings& settings, uint64_t scene_key);
  void invalidate() { for (auto& k : keys_) k.clear(); }
  GLuint depth_array() const { return depth_.get(); }
  // Binds the maps to VCT_TEX_SHADOW_COMPARE (hardware PCF sampler) and VCT_TEX_SHADOW_DEPTH.
  void bind_for_sampling() const;
  size_t memory_bytes() const { return bytes_; }
  int layers() const { return layers_; }

 private:
  GlProgram program_;        // depth only
  GlProgram alpha_program_;  // alpha-tested materials (VCT_SHADOW_ALPHA_TEST)
  GlTexture depth_;
  GlFramebuffer fbo_;
  GlBuffer ubo_;
  GlSampler compare_sampler_, depth_sampler_;
  int size_ = 0, layers_ = 0;
  size_t bytes_ = 0;
  std::vector<std::vector<uint8_t>> keys_;  // per layer: what its map was drawn from
};

struct GBuffer {
  GlTexture albedo, normal, material, params, depth;
  GlFramebuffer fbo;
  int width = 0, height = 0;
  size_t bytes = 0;
  int generation = 0;  // counts re-allocations: what was drawn into the old textures is gone
  void resize(int w, int h);
};

class GeometryPass {
 public:
  explicit GeometryPass(const ShaderLibrary& shaders);
  // Output: the G-buffer. Redrawn only when what it is drawn from changed — the geometry and
  // materials (scene_key), the camera (view_proj), the G-buffer itself, normal mapping — so a
  // light edit reuses it. Returns whether it drew.
  bool execute(const GpuScene& scene, GBuffer& gbuffer, uint64_t scene_key, const glm::mat4& view_proj,
               bool normal_mapping);
  // Something else wrote into the G-buffer (the voxel views clear its depth), or a cancelled
  // frame left it half-drawn: draw it next time.
  void invalidate() { key_.clear(); }

 private:
  GlProgram program_;         // every material (alpha test: discard, depth tested late)
  GlProgram opaque_program_;  // materials without an alpha test: depth tested before shading
  std::vector<uint8_t> key_;
};

class DeferredPass {
 public:
  explicit DeferredPass(const ShaderLibrary& shaders);
  // Output: the lit image in `target`, an RGBA32F texture of width x height. With a sub-sampling
  // factor > 1 the cone-traced gather first runs for one pixel in factor^2 (spec 8.1.8) into
  // half-float textures allocated only then, and the shading pass upsamples it. That gather is
  // reused while `gather_key` (what it reads: G-buffer, camera, traced grid, tracing settings,
  // world) stays the same — a light edit in the viewport re-shades the direct light only.
  // Returns whether the gather ran.
  // The image is shaded in bands of rows with `between_bands` called after each (the renderer's
  // cancel check).
  // `passes` (bits 1 << VCT_PASS_*, the frame UBO's gi.y): render passes to write besides the
  // image, by the shader's VCT_PASSES variant (built on first use) into an RGBA32F array with a
  // layer per pass, allocated only then; 0 runs the plain shader and releases the array.
  bool execute(const GpuScene& scene, const GBuffer& gbuffer, const ShadowPass& shadows,
               GLuint target, int width, int height, int gi_subsample,
               const std::vector<uint8_t>& gather_key, const std::function<void()>& between_bands,
               uint32_t passes = 0);
  // The gather's near field (docs/gi.md "Near field", shaders/near_field.comp), for every pixel
  // into an RGBA16F texture that execute() reads (rgb: the blocked share's light, a: the
  // visibility), allocated only while `on`; off releases it. Reused while `gather_key` stays the
  // same. A pass of its own: inside the shading pass, which keeps the cone tracer's registers
  // live, it cost an H100 1.8 ms at 1080p.
  void near_field(const GBuffer& gbuffer, bool on, int width, int height, const std::vector<uint8_t>& gather_key,
                  const std::function<void()>& between_bands);
  // The last execute's pass `id` (VCT_PASS_*, one it wrote), its first `channels` (1 or 3) as
  // float [height][width][channels], row 0 = bottom.
  std::vector<float> read_pass(int id, int channels) const;
  void invalidate() {
    lo_key_.clear();
    near_key_.clear();
  }
  // Builds the shaders again with `defines` prepended (vct_bench's VCT_COUNT_SAMPLES variant).
  void set_defines(const std::string& defines);
  // The shading program is built for the shadow filter it runs (VCT_SHADOW_FILTER_MAX,
  // shaders/shadows.glsl): on llvmpipe the code of a filter a render does not use still runs.
  // A variant is built on the first frame with each filter and kept.
  void set_shadow_filter(int filter);
  // Frames with no voxel grid to trace use a variant without the final gather (VCT_GATHER_OFF);
  // the others one with the full-rate gather or with the upsampling of the sub-sampled one.
  void set_gather(bool on) { gather_ = on; }
  size_t memory_bytes() const { return lo_bytes_; }
  size_t near_field_bytes() const { return near_bytes_; }
  size_t pass_bytes() const { return pass_bytes_; }

 private:
  void bind_gbuffer(const GBuffer& g) const;  // its textures, point-sampled
  void bind_inputs(const GpuScene& scene, const GBuffer& g, const ShadowPass& shadows) const;
  void dispatch_bands(int width, int height, const std::function<void()>& between) const;
  std::string defines_;
  int shadow_filter_ = VCT_SHADOW_PCSS;
  bool gather_ = true;
  ComputePrograms programs_;  // indirect.comp and deferred.comp's variants, by their defines
  GLuint shading_program(bool passes, int gi_subsample);
  GlSampler point_sampler_;
  GlTexture lo_diffuse_, lo_specular_;
  int lo_w_ = 0, lo_h_ = 0;
  size_t lo_bytes_ = 0;
  std::vector<uint8_t> lo_key_;  // what the sub-sampled gather was computed from
  GlTexture near_;
  int near_w_ = 0, near_h_ = 0;
  size_t near_bytes_ = 0;
  std::vector<uint8_t> near_key_;  // what the near field was computed from
  GlTexture pass_array_;         // the render passes asked for, a layer each
  int pass_w_ = 0, pass_h_ = 0, pass_layers_ = 0;
  uint32_t pass_mask_ = 0;
  size_t pass_bytes_ = 0;
};

}  // namespace vct
