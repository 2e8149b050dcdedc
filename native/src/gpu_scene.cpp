#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <string>

#include <meshoptimizer.h>

#include "passes.h"

namespace vct {
namespace {

struct Vertex {
  float position[3];
  float normal[3];
  float uv[2];
};

// 8x anisotropic filtering, but none on Mesa's llvmpipe: its anisotropic filter misfilters
// magnified textures (a texture of two flat halves seen at 8 pixels per texel came out up to 0.5
// off along the diagonal of the quad it was on and banded near the halves' seam; with none, the
// exact bilinear values: tests/module/test_textured_inputs.py).
float max_anisotropy() {
  static const float value = [] {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return renderer != nullptr && std::strstr(renderer, "llvmpipe") != nullptr ? 1.0f : 8.0f;
  }();
  return value;
}

// Uploads a texture with a full mip chain (glGenerateTextureMipmap); 8-bit sources as RGBA8, or
// sRGB8_A8 when sRGB-encoded so that the sampler decodes them; float ones to RGBA16F (clamped to
// its range).
GlTexture upload_texture(const Texture& t, size_t* bytes) {
  GlTexture tex = make_texture(GL_TEXTURE_2D);
  int levels = 1 + static_cast<int>(std::floor(std::log2(std::max(t.width, t.height))));
  size_t texels = static_cast<size_t>(t.width) * t.height;
  if (t.is_bytes()) {  // 8-bit images go up as they are: no conversion, no copy
    glTextureStorage2D(tex.get(), levels, t.srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, t.width, t.height);
    glTextureSubImage2D(tex.get(), 0, 0, 0, t.width, t.height, GL_RGBA, GL_UNSIGNED_BYTE, t.bytes.data());
    *bytes += texels * 4 * 4 / 3;
  } else if (t.srgb) {
    std::vector<uint8_t> px(texels * 4);
    for (size_t i = 0; i < px.size(); ++i) {
      float v = t.rgba[i];
      if (!(v >= 0.0f)) v = 0.0f;  // NaN too
      px[i] = static_cast<uint8_t>(std::lround(std::min(v, 1.0f) * 255.0f));
    }
    glTextureStorage2D(tex.get(), levels, GL_SRGB8_ALPHA8, t.width, t.height);
    glTextureSubImage2D(tex.get(), 0, 0, 0, t.width, t.height, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
    *bytes += texels * 4 * 4 / 3;
  } else {
    std::vector<float> px(t.rgba.begin(), t.rgba.end());
    for (float& v : px) v = std::isfinite(v) ? std::clamp(v, -65504.0f, 65504.0f) : 0.0f;
    glTextureStorage2D(tex.get(), levels, GL_RGBA16F, t.width, t.height);
    glTextureSubImage2D(tex.get(), 0, 0, 0, t.width, t.height, GL_RGBA, GL_FLOAT, px.data());
    *bytes += texels * 8 * 4 / 3;
  }
  glGenerateTextureMipmap(tex.get());
  glTextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(tex.get(), GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(tex.get(), GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTextureParameterf(tex.get(), GL_TEXTURE_MAX_ANISOTROPY, max_anisotropy());
  return tex;
}

interop::GpuMaterial to_gpu(const Material& m) {
  interop::GpuMaterial g{};
  g.kd = glm::vec4(glm::clamp(m.kd, 0.0f, 1.0f), 0.0f);
  g.ks_ns = glm::vec4(glm::clamp(m.ks, 0.0f, 1.0f), std::clamp(m.ns, 1.0f, 1.0e5f));
  g.emission_f0 = glm::vec4(glm::clamp(m.emission, 0.0f, 65504.0f), std::clamp(m.f0, 0.0f, 1.0f));
  const int params = m.params.empty() ? 0 : (m.params_channels & 7);
  g.textures = glm::ivec4(!m.base_color.empty(), !m.specular.empty(), !m.normal_map.empty(), params);
  g.normal_strength = glm::vec4(m.normal_strength, 0.0f, 0.0f, 0.0f);
  g.uv_u = glm::vec4(m.uv_u, std::clamp(m.alpha, 0.0f, 1.0f));
  g.uv_v = glm::vec4(m.uv_v, m.alpha_threshold >= 0.0f ? std::min(m.alpha_threshold, 1.0f) : -1.0f);
  return g;
}

// The box the voxel grid is fitted to. The scene's bounds, unless the geometry falls apart into
// clusters separated by empty space much wider than they are: per axis, the triangles' extents
// are merged into runs; where the widest gap between two runs is more than four times the wider
// side's extent, only the side the camera is on (nearer to it; with the camera in the gap, the
// side with more surface) is kept. A stray vertex, a cube 1 km off or a triangle at 3e38 would
// otherwise stretch the grid until the room in view gets a few voxels.
void robust_grid_bounds(const std::vector<float>& area, const std::vector<glm::vec3>& tri_lo,
                        const std::vector<glm::vec3>& tri_hi, const glm::vec3& lo, const glm::vec3& hi,
                        const glm::vec3& camera, GpuScene& g) {
  g.grid_lo = lo;
  g.grid_hi = hi;
  g.outlier_area = g.outlier_distance = 0.0f;
  const size_t n = area.size();
  if (n < 2) return;
  std::vector<uint8_t> keep(n, 1);
  std::vector<uint32_t> order;
  bool split = false;
  for (int round = 0; round < 2; ++round)
    for (int k = 0; k < 3; ++k) {
      order.clear();
      for (uint32_t i = 0; i < n; ++i)
        if (keep[i]) order.push_back(i);
      if (order.size() < 2) continue;
      std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return tri_lo[a][k] < tri_lo[b][k]; });
      const float first = tri_lo[order.front()][k];
      float run_hi = tri_hi[order.front()][k], best_gap = 0.0f, cut_lo = 0.0f, cut_hi = 0.0f, last = run_hi;
      for (uint32_t i : order) last = std::max(last, tri_hi[i][k]);
      for (size_t j = 1; j < order.size(); ++j) {
        const float start = tri_lo[order[j]][k];
        if (start - run_hi > best_gap) {
          best_gap = start - run_hi;
          cut_lo = run_hi;
          cut_hi = start;
        }
        run_hi = std::max(run_hi, tri_hi[order[j]][k]);
      }
      if (!(best_gap > 0.0f)) continue;
      // The gap must dwarf both sides in every direction, not only along this axis: flat parts
      // (a floor and a table top, a floor and a ceiling) have no extent across their plane, so
      // any gap between them was 'far' and the floor was dropped (its shadows and GI with it).
      glm::vec3 lo_l(INFINITY), hi_l(-INFINITY), lo_r(INFINITY), hi_r(-INFINITY);
      double area_left = 0.0, area_right = 0.0;
      for (uint32_t i : order) {
        if (tri_hi[i][k] <= cut_lo) {
          area_left += area[i];
          lo_l = glm::min(lo_l, tri_lo[i]);
          hi_l = glm::max(hi_l, tri_hi[i]);
        } else {
          area_right += area[i];
          lo_r = glm::min(lo_r, tri_lo[i]);
          hi_r = glm::max(hi_r, tri_hi[i]);
        }
      }
      const glm::vec3 ext_l = hi_l - lo_l, ext_r = hi_r - lo_r;
      const float left = std::max(ext_l.x, std::max(ext_l.y, ext_l.z));
      const float right = std::max(ext_r.x, std::max(ext_r.y, ext_r.z));
      if (!(best_gap > 4.0f * std::max(left, right))) continue;
      const float c = camera[k];
      const float d_left = c <= cut_lo ? std::max(first - c, 0.0f) : c - cut_lo;
      const float d_right = c >= cut_hi ? std::max(c - last, 0.0f) : cut_hi - c;
      const bool keep_left = (c > cut_lo && c < cut_hi) ? area_left >= area_right : d_left <= d_right;
      for (uint32_t i : order)
        if ((tri_hi[i][k] <= cut_lo) != keep_left) keep[i] = 0;
      split = true;
    }
  if (!split) return;
  glm::vec3 new_lo(INFINITY), new_hi(-INFINITY);
  double total = 0.0, outside = 0.0;
  for (size_t i = 0; i < n; ++i) {
    total += area[i];
    if (keep[i]) {
      new_lo = glm::min(new_lo, tri_lo[i]);
      new_hi = glm::max(new_hi, tri_hi[i]);
    } else {
      outside += area[i];
    }
  }
  float farthest = 0.0f;
  for (size_t i = 0; i < n; ++i)
    if (!keep[i]) {
      glm::vec3 d = glm::max(glm::max(new_lo - tri_hi[i], tri_lo[i] - new_hi), glm::vec3(0.0f));
      farthest = std::max(farthest, glm::length(d));
    }
  g.grid_lo = new_lo;
  g.grid_hi = new_hi;
  g.outlier_area = total > 0.0 ? static_cast<float>(outside / total) : 0.0f;
  g.outlier_distance = farthest;
}

GlVertexArray make_vertex_array(GLuint vbo, GLuint ibo) {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  GlVertexArray vao(id);
  for (GLuint a : {0u, 1u, 2u}) {
    glEnableVertexArrayAttrib(id, a);
    glVertexArrayAttribBinding(id, a, 0);
  }
  glVertexArrayAttribFormat(id, 0, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, position));
  glVertexArrayAttribFormat(id, 1, 3, GL_FLOAT, GL_FALSE, offsetof(Vertex, normal));
  glVertexArrayAttribFormat(id, 2, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, uv));
  glVertexArrayVertexBuffer(id, 0, vbo, 0, sizeof(Vertex));
  glVertexArrayElementBuffer(id, ibo);
  return vao;
}

}  // namespace

void GpuScene::upload_materials(const Scene& scene) {
  // Materials: slot 0 is the default (id -1), scene material i is slot i + 1.
  materials.clear();
  textures.clear();
  texture_bytes = 0;
  materials.push_back(to_gpu(Material{}));
  textures.emplace_back();
  for (const Material& m : scene.materials) {
    materials.push_back(to_gpu(m));
    MaterialTextures t;
    if (!m.base_color.empty()) t.base_color = upload_texture(m.base_color, &texture_bytes);
    if (!m.specular.empty()) t.specular = upload_texture(m.specular, &texture_bytes);
    if (!m.normal_map.empty()) t.normal_map = upload_texture(m.normal_map, &texture_bytes);
    if (!m.params.empty() && (m.params_channels & 7) != 0) t.params = upload_texture(m.params, &texture_bytes);
    textures.push_back(std::move(t));
  }
  upload_buffer(material_buffer, material_capacity, materials.data(),
                materials.size() * sizeof(interop::GpuMaterial));
  any_alpha_tested = std::any_of(materials.begin(), materials.end(),
                                 [](const interop::GpuMaterial& g) { return g.uv_v.w >= 0.0f; });
  last_upload.materials = true;
  last_upload.bytes += texture_bytes + materials.size() * sizeof(interop::GpuMaterial);
}

void GpuScene::upload_mesh(const Mesh& m, GpuMesh& g) {
  // One vertex buffer; triangles bucketed by material so each material is one draw.
  std::vector<Vertex> verts;
  verts.reserve(m.positions.size());
  int max_id = -1;
  for (int32_t id : m.material_ids) max_id = std::max(max_id, id);
  std::vector<std::vector<uint32_t>> buckets(static_cast<size_t>(max_id + 2));
  for (size_t i = 0; i < m.positions.size(); ++i) {
    Vertex v{};
    std::memcpy(v.position, &m.positions[i], sizeof(v.position));
    glm::vec3 n = m.normals[i];
    float len = glm::length(n);
    n = len > 1e-20f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);  // zero-length normals are guarded
    std::memcpy(v.normal, &n, sizeof(v.normal));
    if (!m.uvs.empty()) std::memcpy(v.uv, &m.uvs[i], sizeof(v.uv));
    verts.push_back(v);
  }
  g.triangles = 0;
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const glm::uvec3 tri = m.triangles[t];
    // Zero-area triangles rasterise to nothing (under any transform) and only cost time.
    glm::vec3 e = glm::cross(m.positions[tri.y] - m.positions[tri.x], m.positions[tri.z] - m.positions[tri.x]);
    if (!(glm::dot(e, e) > 0.0f)) continue;
    auto& b = buckets[static_cast<size_t>(m.material_ids[t] + 1)];
    b.push_back(tri.x);
    b.push_back(tri.y);
    b.push_back(tri.z);
    ++g.triangles;
  }
  // Object-space clusters for the grid fit: triangles grouped by the cell of an 8^3 grid over the
  // mesh that their centroid falls in, each cluster the box of its triangles and their area.
  g.clusters.clear();
  if (g.triangles) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const auto& b : buckets)
      for (uint32_t i : b) {
        lo = glm::min(lo, m.positions[i]);
        hi = glm::max(hi, m.positions[i]);
      }
    constexpr int kCells = 8;
    const glm::vec3 extent = glm::max(hi - lo, glm::vec3(1e-30f));
    std::vector<int> cell_cluster(kCells * kCells * kCells, -1);
    for (const auto& b : buckets)
      for (size_t j = 0; j + 2 < b.size(); j += 3) {
        const glm::vec3 p0 = m.positions[b[j]], p1 = m.positions[b[j + 1]], p2 = m.positions[b[j + 2]];
        const glm::vec3 cell = glm::clamp((p0 + p1 + p2) / 3.0f - lo, glm::vec3(0.0f), extent) / extent * float(kCells);
        const glm::ivec3 c = glm::clamp(glm::ivec3(cell), glm::ivec3(0), glm::ivec3(kCells - 1));
        int& slot = cell_cluster[(c.z * kCells + c.y) * kCells + c.x];
        if (slot < 0) {
          slot = static_cast<int>(g.clusters.size());
          g.clusters.push_back({glm::vec3(INFINITY), glm::vec3(-INFINITY), 0.0f});
        }
        MeshCluster& cl = g.clusters[static_cast<size_t>(slot)];
        cl.lo = glm::min(cl.lo, glm::min(p0, glm::min(p1, p2)));
        cl.hi = glm::max(cl.hi, glm::max(p0, glm::max(p1, p2)));
        cl.area += 0.5f * glm::length(glm::cross(p1 - p0, p2 - p0));
      }
  }
  std::vector<uint32_t> index_data;
  index_data.reserve(g.triangles * 3);
  g.draws.clear();
  for (size_t mi = 0; mi < buckets.size(); ++mi) {
    if (buckets[mi].empty()) continue;
    g.draws.push_back({static_cast<uint32_t>(mi), static_cast<uint32_t>(index_data.size()),
                       static_cast<uint32_t>(buckets[mi].size())});
    index_data.insert(index_data.end(), buckets[mi].begin(), buckets[mi].end());
  }
  static_assert(sizeof(Vertex) == kLodVertexFloats * sizeof(float), "Vertex layout");
  g.cpu_vertices.resize(verts.size() * kLodVertexFloats);
  if (!verts.empty()) std::memcpy(g.cpu_vertices.data(), verts.data(), verts.size() * sizeof(Vertex));
  g.buckets = std::move(buckets);
  g.vertex_bytes = verts.size() * sizeof(Vertex);
  g.index_bytes = index_data.size() * sizeof(uint32_t);
  g.vertices = make_buffer(g.vertex_bytes, verts.data());
  g.indices = make_buffer(g.index_bytes, index_data.data());
  g.vao = make_vertex_array(g.vertices.get(), g.indices.get());
  g.lod_error = -1.0f;  // built again for the new geometry
  g.lod_vao.reset();
  g.lod_vertices.reset();
  g.lod_indices.reset();
  g.lod_draws.clear();
  g.lod_triangles = 0;
  g.revision = m.revision;
  ++last_upload.meshes;
  last_upload.bytes += g.vertex_bytes + g.index_bytes;
}

void GpuScene::fit_bounds(const Scene& scene) {
  // Per visible instance: its exact world bounds (every vertex through its matrix) and its
  // clusters' world boxes, kept from the last call while its mesh and matrix are the same, so a
  // move costs that one instance's vertices.
  std::vector<InstanceFit> fits(instance_mesh.size());
  for (size_t k = 0; k < instance_mesh.size(); ++k) {
    const GpuMesh& g = meshes[instance_mesh[k]];
    const glm::mat4& t = instances[k].model;
    if (k < fits_.size() && fits_[k].mesh_revision == g.revision && fits_[k].model == t) {
      fits[k] = std::move(fits_[k]);
      continue;
    }
    InstanceFit& f = fits[k];
    f.mesh_revision = g.revision;
    f.model = t;
    f.lo = glm::vec3(INFINITY);
    f.hi = glm::vec3(-INFINITY);
    auto finite = [](const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    const size_t n = g.cpu_vertices.size() / kLodVertexFloats;
    for (size_t i = 0; i < n; ++i) {
      const float* v = g.cpu_vertices.data() + i * kLodVertexFloats;
      const glm::vec3 w(t * glm::vec4(v[0], v[1], v[2], 1.0f));
      if (!finite(w)) continue;
      f.lo = glm::min(f.lo, w);
      f.hi = glm::max(f.hi, w);
    }
    // Surface area scales by |det|^(2/3) under a uniform scale (an estimate otherwise: it only
    // weighs which cluster of the scene is the bulk).
    const float area_scale = std::pow(std::abs(glm::determinant(glm::mat3(t))), 2.0f / 3.0f);
    for (const MeshCluster& c : g.clusters) {
      glm::vec3 lo(INFINITY), hi(-INFINITY);
      for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p(corner & 1 ? c.hi.x : c.lo.x, corner & 2 ? c.hi.y : c.lo.y, corner & 4 ? c.hi.z : c.lo.z);
        const glm::vec3 w(t * glm::vec4(p, 1.0f));
        lo = glm::min(lo, w);
        hi = glm::max(hi, w);
      }
      if (!finite(lo) || !finite(hi)) continue;
      f.cluster_lo.push_back(lo);
      f.cluster_hi.push_back(hi);
      f.cluster_area.push_back(c.area * area_scale);
    }
  }
  fits_ = std::move(fits);
  std::vector<glm::vec3> tri_lo, tri_hi;
  std::vector<float> areas;
  bounds_lo = glm::vec3(INFINITY);
  bounds_hi = glm::vec3(-INFINITY);
  has_geometry = false;
  for (const InstanceFit& f : fits_) {
    if (f.cluster_lo.empty() || !(f.lo.x <= f.hi.x)) continue;
    bounds_lo = glm::min(bounds_lo, f.lo);
    bounds_hi = glm::max(bounds_hi, f.hi);
    has_geometry = true;
    tri_lo.insert(tri_lo.end(), f.cluster_lo.begin(), f.cluster_lo.end());
    tri_hi.insert(tri_hi.end(), f.cluster_hi.begin(), f.cluster_hi.end());
    areas.insert(areas.end(), f.cluster_area.begin(), f.cluster_area.end());
  }
  if (!has_geometry) bounds_lo = bounds_hi = glm::vec3(0.0f);
  // The grid fit (robust_grid_bounds) on the instances' clusters instead of every triangle: the
  // same gaps wherever they are wider than a cluster (an eighth of its mesh's extent), at a cost
  // that does not grow with the triangle count.
  const glm::vec3 camera_position(glm::inverse(scene.camera.view)[3]);
  robust_grid_bounds(areas, tri_lo, tri_hi, bounds_lo, bounds_hi, camera_position, *this);
}

bool GpuScene::sync(const Scene& scene, const Settings& settings) {
  (void)settings;
  last_upload = Uploads{};
  if (scene_id != scene.id) {  // another scene: nothing of the last one is kept
    meshes.clear();
    fits_.clear();
    material_revision = instance_revision = revision = ~0ull;
    scene_id = scene.id;
  }
  if (revision == scene.revision) return false;
  if (material_revision != scene.material_revision) {
    upload_materials(scene);
    material_revision = scene.material_revision;
  }
  meshes.resize(scene.meshes.size());
  bool mesh_changed = false;
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    if (meshes[i].revision != scene.meshes[i].revision || !meshes[i].vao) {
      upload_mesh(scene.meshes[i], meshes[i]);
      mesh_changed = true;
    }
  if (instance_revision != scene.instance_revision || mesh_changed) {
    instance_mesh.clear();
    instances.clear();
    instance_scale_.clear();
    instance_mirrored_.clear();
    for (const Instance& in : scene.instances) {
      if (!in.visible || in.mesh >= meshes.size()) continue;
      instance_mesh.push_back(in.mesh);
      interop::GpuInstance gi{};
      gi.model = in.transform;
      gi.normal = glm::mat4(normal_matrix(in.transform));
      instances.push_back(gi);
      instance_scale_.push_back(max_scale(in.transform));
      instance_mirrored_.push_back(glm::determinant(glm::mat3(in.transform)) < 0.0f);
    }
    if (instance_revision != scene.instance_revision) {
      upload_buffer(instance_buffer, instance_capacity, instances.data(),
                    std::max<size_t>(instances.size(), 1) * sizeof(interop::GpuInstance));
      last_upload.transforms = instances.size();
      last_upload.bytes += instances.size() * sizeof(interop::GpuInstance);
    }
    instance_revision = scene.instance_revision;
  }
  triangles = 0;
  vertex_bytes = index_bytes = 0;
  for (const GpuMesh& g : meshes) {
    vertex_bytes += g.vertex_bytes;
    index_bytes += g.index_bytes;
  }
  for (uint32_t mi : instance_mesh) triangles += meshes[mi].triangles;
  fit_bounds(scene);
  voxel_triangles = 0;  // (prepare_voxel_lod counts them when the voxelization runs)
  lod_world_error_ = -1.0f;  // instances or meshes changed: check the LOD meshes again
  revision = scene.revision;
  check_gl("scene upload");
  return true;
}

void GpuScene::upload_lights(const Scene& scene, const Settings& settings) {
  lights.clear();
  // Shadow frusta cover the voxel grid's box: the scene, or its cluster around the camera when
  // something far away would stretch a sun's map to uselessness (robust_grid_bounds).
  glm::vec3 lo = grid_lo, hi = grid_hi;
  if (!has_geometry) lo = hi = glm::vec3(0.0f);
  int layer = 0;
  for (const Light& l : scene.lights) {
    LightFrustum fr = light_frustum(l, lo, hi);
    interop::GpuLight g{};
    g.view_proj = fr.view_proj;
    g.position_radius = glm::vec4(l.position, l.radius);
    g.direction_fov = glm::vec4(glm::normalize(l.direction), fr.half_size);
    bool shadowed = l.cast_shadow && settings.shadow_filter != ShadowFilter::None && has_geometry;
    g.intensity = glm::vec4(l.intensity, shadowed ? 1.0f : 0.0f);
    g.cone = glm::vec4(l.cone_cos, std::max(l.cone_smooth, 0.0f), l.profile_power, l.distant ? 1.0f : 0.0f);
    float axis_len = glm::length(l.profile_axis);
    g.profile_axis = glm::vec4(axis_len > 0 ? l.profile_axis / axis_len : glm::vec3(0, 0, -1), 0.0f);
    g.shadow = glm::vec4(shadowed ? static_cast<float>(layer) : -1.0f, settings.shadow_bias_constant,
                         settings.shadow_bias_normal, 1.0f / static_cast<float>(settings.shadow_map_size));
    glm::mat3 frame;
    const int face = light_face(l, frame);
    g.clip = glm::vec4(fr.near_plane, fr.far_plane, static_cast<float>(face), 0.0f);
    g.frame_x = glm::vec4(frame[0], 0.0f);
    g.frame_y = glm::vec4(frame[1], 0.0f);
    g.frame_z = glm::vec4(frame[2], 0.0f);
    if (shadowed) ++layer;
    lights.push_back(g);
  }
  upload_buffer(light_buffer, light_capacity, lights.data(), lights.size() * sizeof(interop::GpuLight));
}

void GpuScene::build_lod(GpuMesh& g, float max_error) {
  g.lod_error = max_error;
  g.lod_vao.reset();
  g.lod_vertices.reset();
  g.lod_indices.reset();
  g.lod_draws.clear();
  g.lod_triangles = 0;
  if (max_error == 0.0f) return;  // the full mesh
  const size_t vertex_count = g.cpu_vertices.size() / kLodVertexFloats;
  const float* all_vertices = g.cpu_vertices.data();
  const size_t stride = kLodVertexFloats * sizeof(float);
  std::vector<float> lod_vertices;  // this LOD's own vertices: one per position and material
  std::vector<uint32_t> lod_indices, out, local, remap(vertex_count);
  std::vector<float> positions, normal_sum;
  for (size_t mi = 0; mi < g.buckets.size(); ++mi) {
    const std::vector<uint32_t>& in = g.buckets[mi];
    if (in.empty()) continue;
    // Blender's corner normals split every vertex of a hard edge (and the exporter every corner):
    // triangles that share only a position must count as connected, or nothing simplifies. So
    // the simplifier gets this material's unique positions (no unreferenced duplicates either:
    // they would lock every vertex they sit on). Each position's vertex gets the mean of its
    // corners' normals, which the voxelization uses to turn a simplified triangle's own plane
    // normal to the side the surface faces (at a cube's corner that mean leans into every face).
    size_t unique = meshopt_generateVertexRemap(remap.data(), in.data(), in.size(), all_vertices, vertex_count,
                                                stride);
    positions.assign(unique * 3, 0.0f);
    normal_sum.assign(unique * 3, 0.0f);
    const size_t base = lod_vertices.size() / kLodVertexFloats;
    lod_vertices.resize(lod_vertices.size() + unique * kLodVertexFloats);
    local.resize(in.size());
    for (size_t i = 0; i < in.size(); ++i) {
      const uint32_t u = remap[in[i]];
      const float* v = all_vertices + static_cast<size_t>(in[i]) * kLodVertexFloats;
      local[i] = u;
      std::memcpy(&positions[3 * u], v, 12);
      std::memcpy(&lod_vertices[(base + u) * kLodVertexFloats], v, stride);  // position, uv
      for (int k = 0; k < 3; ++k) normal_sum[3 * u + k] += v[3 + k];
    }
    for (size_t u = 0; u < unique; ++u) {
      glm::vec3 n(normal_sum[3 * u], normal_sum[3 * u + 1], normal_sum[3 * u + 2]);
      float len = glm::length(n);
      if (len > 1e-6f) std::memcpy(&lod_vertices[(base + u) * kLodVertexFloats + 3], &(n /= len), 12);
    }
    out.resize(in.size());
    // meshoptimizer's error is relative to the extent of the positions it is given.
    const float scale = meshopt_simplifyScale(positions.data(), unique, 12);
    const float target = scale > 0.0f ? max_error / scale : 0.0f;
    // No triangle budget (target index count 0): as far as the error bound allows. Each mesh is
    // simplified alone, so its open borders (a wall of a room made of separate objects) are
    // borders: meshoptimizer moves a border vertex only along its border, within the bound, so a
    // straight outline stays exactly where it is (and the wall next to it closes against it).
    size_t n = meshopt_simplify(out.data(), local.data(), local.size(), positions.data(), unique, 12, 0, target,
                                0, nullptr);
    if (n == 0) continue;
    g.lod_draws.push_back({static_cast<uint32_t>(mi), static_cast<uint32_t>(lod_indices.size()),
                           static_cast<uint32_t>(n)});
    for (size_t i = 0; i < n; ++i) lod_indices.push_back(static_cast<uint32_t>(base + out[i]));
  }
  g.lod_triangles = lod_indices.size() / 3;
  if (!lod_indices.empty()) {
    g.lod_vertices = make_buffer(lod_vertices.size() * sizeof(float), lod_vertices.data());
    g.lod_indices = make_buffer(lod_indices.size() * sizeof(uint32_t), lod_indices.data());
    g.lod_vao = make_vertex_array(g.lod_vertices.get(), g.lod_indices.get());
  }
}

void GpuScene::prepare_voxel_lod(float max_error) {
  if (!(max_error > 0.0f)) max_error = 0.0f;
  if (max_error == lod_world_error_) return;
  lod_world_error_ = max_error;
  // Per mesh, the strictest bound any of its visible instances needs: a surface moves by at most
  // the object-space error times the instance's largest scale.
  std::vector<float> mesh_scale(meshes.size(), -1.0f);  // < 0: not drawn
  for (size_t k = 0; k < instance_mesh.size(); ++k)
    mesh_scale[instance_mesh[k]] = std::max(mesh_scale[instance_mesh[k]], instance_scale_[k]);
  for (size_t i = 0; i < meshes.size(); ++i) {
    GpuMesh& g = meshes[i];
    if (mesh_scale[i] < 0.0f) continue;  // not drawn: built when it is
    if (mesh_scale[i] == 0.0f) {  // collapsed to a point by a zero scale: any LOD does
      if (g.lod_error < 0.0f) build_lod(g, 0.0f);
      continue;
    }
    if (max_error == 0.0f) {
      if (g.lod_error != 0.0f) build_lod(g, 0.0f);
      continue;
    }
    const float needed = max_error / mesh_scale[i];
    if (!std::isfinite(needed)) {
      if (g.lod_error < 0.0f) build_lod(g, 0.0f);
      continue;
    }
    // Kept while the needed bound is in [built, 2 built]: a scale-up needs a finer LOD, a
    // scale-down by more than 2x makes the old one needlessly fine.
    if (g.lod_error > 0.0f && needed >= g.lod_error * (1.0f - 1e-5f) && needed <= 2.0f * g.lod_error) continue;
    build_lod(g, needed);
  }
  voxel_triangles = 0;
  for (uint32_t mi : instance_mesh) {
    const GpuMesh& g = meshes[mi];
    voxel_triangles += g.lod_indices ? g.lod_triangles : g.triangles;
  }
  check_gl("voxelization LOD mesh");
}

bool GpuScene::instance_outside(size_t k, const glm::mat4& view_proj) const {
  if (k >= fits_.size() || k >= instances.size() || fits_[k].model != instances[k].model) return false;
  const InstanceFit& f = fits_[k];
  if (!(f.lo.x <= f.hi.x)) return false;  // (no finite vertex: nothing to judge by)
  // Per side plane (x <= w, -x <= w, y <= w, -y <= w in clip space, 1 % wider: a jittered or
  // slightly different projection stays inside), outside when all eight corners are: the plane
  // is a half-space in world space, so the whole box is then beyond it.
  int out[4] = {0, 0, 0, 0};
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec4 c = view_proj * glm::vec4(corner & 1 ? f.hi.x : f.lo.x, corner & 2 ? f.hi.y : f.lo.y,
                                              corner & 4 ? f.hi.z : f.lo.z, 1.0f);
    const float w = 1.01f * c.w;
    out[0] += c.x > w;
    out[1] += -c.x > w;
    out[2] += c.y > w;
    out[3] += -c.y > w;
  }
  return out[0] == 8 || out[1] == 8 || out[2] == 8 || out[3] == 8;
}

namespace {
bool frustum_culling_on() {
  const char* e = std::getenv("VCT_FRUSTUM_CULL");  // (read per pass: tests switch it)
  return !(e && std::string(e) == "0");
}
}  // namespace

void GpuScene::draw_all(bool bind_material_textures, GLint material_uniform, bool voxel_lod,
                        GLint lod_uniform, int alpha_tested, GLuint opaque_program,
                        const glm::mat4* cull) const {
  if (!frustum_culling_on()) cull = nullptr;
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VCT_SSBO_INSTANCES, instance_buffer.get());
  GLint current = 0;
  if (opaque_program) glGetIntegerv(GL_CURRENT_PROGRAM, &current);
  const GLuint tested_program = static_cast<GLuint>(current);
  GLuint bound = tested_program;
  for (size_t k = 0; k < instance_mesh.size(); ++k) {
    if (cull && instance_outside(k, *cull)) {
      ++instances_culled;
      continue;
    }
    const GpuMesh& g = meshes[instance_mesh[k]];
    const bool lod = voxel_lod && g.lod_indices;
    glUniform1ui(VCT_LOC_INSTANCE, static_cast<GLuint>(k));
    if (opaque_program) {  // (uniforms are per program: the one not bound now gets them too)
      glProgramUniform1ui(tested_program, VCT_LOC_INSTANCE, static_cast<GLuint>(k));
      glProgramUniform1ui(opaque_program, VCT_LOC_INSTANCE, static_cast<GLuint>(k));
      if (lod_uniform >= 0) {
        glProgramUniform1i(tested_program, lod_uniform, lod ? 1 : 0);
        glProgramUniform1i(opaque_program, lod_uniform, lod ? 1 : 0);
      }
    }
    // A mirrored instance turns its triangles' winding around: its front faces (gl_FrontFacing,
    // which the G-buffer's double-sided normals read) are the clockwise ones on screen.
    glFrontFace(instance_mirrored_[k] ? GL_CW : GL_CCW);
    if (lod_uniform >= 0) glUniform1i(lod_uniform, lod ? 1 : 0);
    glBindVertexArray(lod ? g.lod_vao.get() : g.vao.get());
    for (const DrawRange& d : lod ? g.lod_draws : g.draws) {
      const bool tested = materials[d.material].uv_v.w >= 0.0f;
      if (alpha_tested >= 0 && tested != (alpha_tested == 1)) continue;
      if (opaque_program) {
        const GLuint want = tested ? tested_program : opaque_program;
        if (want != bound) {
          glUseProgram(want);
          bound = want;
        }
      }
      if (bind_material_textures) {
        const MaterialTextures& t = textures[d.material];
        glBindTextureUnit(VCT_TEX_BASE_COLOR, t.base_color.get());
        glBindTextureUnit(VCT_TEX_SPECULAR, t.specular.get());
        glBindTextureUnit(VCT_TEX_NORMAL_MAP, t.normal_map.get());
        glBindTextureUnit(VCT_TEX_PARAMS, t.params.get());
      }
      if (material_uniform >= 0) glUniform1ui(material_uniform, d.material);
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(d.index_count), GL_UNSIGNED_INT,
                     reinterpret_cast<const void*>(static_cast<uintptr_t>(d.first_index) * 4));
    }
  }
  if (opaque_program && bound != tested_program) glUseProgram(tested_program);
  glFrontFace(GL_CCW);
}

}  // namespace vct
