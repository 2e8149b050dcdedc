#include "scene.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace vct {
namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

uint64_t Scene::next_id() {
  static std::atomic<uint64_t> counter{1};
  return counter++;
}

uint64_t Scene::next_revision() {
  static std::atomic<uint64_t> counter{1};
  return counter++;
}

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const auto& i : instances)
    if (i.visible && i.mesh < meshes.size()) n += meshes[i.mesh].triangles.size();
  return n;
}

bool Scene::bounds(glm::vec3& lo, glm::vec3& hi) const {
  bool any = false;
  lo = glm::vec3(INFINITY);
  hi = glm::vec3(-INFINITY);
  for (const auto& i : instances) {
    if (!i.visible || i.mesh >= meshes.size()) continue;
    for (const auto& p : meshes[i.mesh].positions) {
      glm::vec3 w(i.transform * glm::vec4(p, 1.0f));
      if (!finite(w)) continue;
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
      any = true;
    }
  }
  return any;
}

glm::mat3 normal_matrix(const glm::mat4& transform) {
  const glm::mat3 a(transform);
  // Cofactor matrix (column-major): column i is the cross product of the other two columns.
  glm::mat3 c(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
  return glm::determinant(a) < 0.0f ? -c : c;
}

float max_scale(const glm::mat4& transform) {
  const glm::mat3 a(transform);
  const glm::mat3 ata = glm::transpose(a) * a;
  // Power iteration on A^T A (symmetric, positive semi-definite): converges to the largest
  // eigenvalue; started from the largest column so that it never starts orthogonal to it.
  glm::vec3 v(1.0f, 0.0f, 0.0f);
  float best = -1.0f;
  for (int k = 0; k < 3; ++k) {
    float l = glm::dot(a[k], a[k]);
    if (l > best) {
      best = l;
      v = glm::vec3(0.0f);
      v[k] = 1.0f;
    }
  }
  float lambda = best;
  for (int it = 0; it < 32; ++it) {
    glm::vec3 w = ata * v;
    float len = glm::length(w);
    if (!(len > 0.0f) || !std::isfinite(len)) break;
    lambda = len;
    v = w / len;
  }
  return std::sqrt(std::max(lambda, best));
}

void validate(const Mesh& mesh, size_t material_count) {
  if (mesh.normals.size() != mesh.positions.size())
    throw std::invalid_argument("mesh: normals must have one row per position");
  if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size())
    throw std::invalid_argument("mesh: uvs must be empty or have one row per position");
  if (mesh.material_ids.size() != mesh.triangles.size())
    throw std::invalid_argument("mesh: material_ids must have one entry per triangle");
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    if (!finite(mesh.positions[i]) || !finite(mesh.normals[i]))
      throw std::invalid_argument("mesh: vertex " + std::to_string(i) +
                                  " has a NaN or infinite position or normal");
  const auto n = static_cast<uint32_t>(mesh.positions.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (tri.x >= n || tri.y >= n || tri.z >= n)
      throw std::invalid_argument("mesh: triangle " + std::to_string(t) +
                                  " indexes a vertex out of range");
    int mid = mesh.material_ids[t];
    if (mid < -1 || mid >= static_cast<int>(material_count))
      throw std::invalid_argument("mesh: triangle " + std::to_string(t) + " has material id " +
                                  std::to_string(mid) + " but the scene has " +
                                  std::to_string(material_count) + " materials");
  }
}

void validate(const glm::mat4& t, const Mesh& mesh) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(t[i][j])) throw std::invalid_argument("instance: transform must be finite");
  if (std::abs(t[0][3]) + std::abs(t[1][3]) + std::abs(t[2][3]) > 0.0f || t[3][3] != 1.0f)
    throw std::invalid_argument("instance: transform must be affine (last row 0, 0, 0, 1)");
  if (mesh.positions.empty()) return;
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const auto& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  for (int c = 0; c < 8; ++c) {
    glm::vec3 p(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
    if (!finite(glm::vec3(t * glm::vec4(p, 1.0f))))
      throw std::invalid_argument("instance: transform takes the mesh outside the float range");
  }
}

void validate(const Light& l) {
  if (!finite(l.position) || !finite(l.direction) || !finite(l.intensity) || !finite(l.profile_axis))
    throw std::invalid_argument("light: position, direction, intensity and axis must be finite");
  if (glm::length(l.direction) < 1e-6f) throw std::invalid_argument("light: direction is zero");
  if (l.intensity.x < 0 || l.intensity.y < 0 || l.intensity.z < 0)
    throw std::invalid_argument("light: intensity must not be negative");
  if (!(l.fov > 1e-4f && l.fov < 3.05f))
    throw std::invalid_argument("light: fov must be in (0, 3.05) radians (a perspective shadow map)");
  if (!(l.radius >= 0.0f) || !std::isfinite(l.radius))
    throw std::invalid_argument("light: radius must be >= 0");
  if (l.distant && !(l.ortho_extent > 0.0f && std::isfinite(l.ortho_extent)))
    throw std::invalid_argument("light: a distant light needs ortho_extent > 0");
  if (l.frame != glm::mat3(0.0f)) {
    for (int i = 0; i < 3; ++i) {
      if (!finite(l.frame[i])) throw std::invalid_argument("light: frame must be finite");
      for (int j = 0; j < 3; ++j)
        if (std::abs(glm::dot(l.frame[i], l.frame[j]) - (i == j ? 1.0f : 0.0f)) > 1e-3f)
          throw std::invalid_argument("light: frame must be orthonormal (rows: its x, y, z axes)");
    }
    if (l.distant || std::abs(l.fov - 1.5707964f) > 1e-4f)
      throw std::invalid_argument("light: a frame is for the 90-degree faces of a point, area or wide spot light");
    glm::mat3 f;
    if (light_face(l, f) == 0)
      throw std::invalid_argument("light: direction must be one of the frame's six axes");
  }
}

int light_face(const Light& l, glm::mat3& frame) {
  frame = l.frame;
  if (l.distant || std::abs(l.fov - 1.5707964f) > 1e-4f) return 0;
  const glm::vec3 d = glm::normalize(l.direction);
  if (frame == glm::mat3(0.0f)) {
    // No frame given: a frustum along a world axis is a face of the world's cube.
    int zeros = (d.x == 0.0f) + (d.y == 0.0f) + (d.z == 0.0f);
    if (zeros != 2) return 0;
    frame = glm::mat3(1.0f);
  }
  for (int k = 0; k < 3; ++k) {
    float c = glm::dot(d, frame[k]);
    if (std::abs(c) > 1.0f - 1e-4f) return c > 0.0f ? k + 1 : -(k + 1);
  }
  return 0;
}

void validate(const Camera& c) {
  if (!(c.near_plane > 0.0f) || !(c.far_plane > c.near_plane) || !std::isfinite(c.far_plane))
    throw std::invalid_argument("camera: need 0 < near < far (finite)");
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(c.view[i][j]) || !std::isfinite(c.projection[i][j]))
        throw std::invalid_argument("camera: matrices must be finite");
}

void validate(const Settings& s) {
  if (s.shadow_map_size < 16 || s.shadow_map_size > 8192)
    throw std::invalid_argument("settings: shadow_map_size must be in [16, 8192]");
  if (!(s.pcss_light_size_scale >= 0.0f) || !std::isfinite(s.pcss_light_size_scale))
    throw std::invalid_argument("settings: pcss_light_size_scale must be >= 0");
  if (!std::isfinite(s.shadow_bias_constant) || !std::isfinite(s.shadow_bias_normal))
    throw std::invalid_argument("settings: shadow biases must be finite");
  if (s.voxel_resolution < 16 || s.voxel_resolution > 512)
    throw std::invalid_argument("settings: voxel_resolution must be in [16, 512]");
  if (s.diffuse_cones != 1 && s.diffuse_cones != 5 && s.diffuse_cones != 9 && s.diffuse_cones != 16)
    throw std::invalid_argument("settings: diffuse_cones must be 1, 5, 9 or 16");
  if (s.bounces < 0 || s.bounces > 16) throw std::invalid_argument("settings: bounces must be in [0, 16]");
  if (!(s.step_scale >= 0.05f && s.step_scale <= 4.0f))
    throw std::invalid_argument("settings: step_scale must be in [0.05, 4]");
  if (!(s.opacity_threshold > 0.0f && s.opacity_threshold <= 1.0f))
    throw std::invalid_argument("settings: opacity_threshold must be in (0, 1]");
  if (!(std::abs(s.mip_bias) <= 8.0f)) throw std::invalid_argument("settings: mip_bias must be in [-8, 8]");
  if (!(s.max_distance > 0.0f && s.max_distance <= 4.0f))
    throw std::invalid_argument("settings: max_distance must be in (0, 4] grid extents");
  if (!(s.specular_aperture_max > 0.0f && s.specular_aperture_max < 3.0f))
    throw std::invalid_argument("settings: specular_aperture_max must be in (0, 3) rad");
  if (!(s.ao_distance_scale > 0.0f) || !std::isfinite(s.ao_distance_scale))
    throw std::invalid_argument("settings: ao_distance_scale must be > 0");
  if (!(s.voxel_lod_error >= 0.0f && s.voxel_lod_error <= 4.0f))
    throw std::invalid_argument("settings: voxel_lod_error must be in [0, 4] voxels");
  if (s.gi_subsample != 1 && s.gi_subsample != 2 && s.gi_subsample != 4)
    throw std::invalid_argument("settings: gi_subsample must be 1, 2 or 4");
  if (s.gi_subsample_min_rows < 0 || s.gi_subsample_min_rows > 65536)
    throw std::invalid_argument("settings: gi_subsample_min_rows must be in 0..65536");
  if (s.voxel_debug_mip < 0 || s.voxel_debug_mip > 12)
    throw std::invalid_argument("settings: voxel_debug_mip must be in [0, 12]");
  if (s.grid_override) {
    glm::vec3 e = s.grid_max - s.grid_min;
    if (!(e.x > 0 && e.y > 0 && e.z > 0) || !std::isfinite(e.x + e.y + e.z))
      throw std::invalid_argument("settings: grid_max must exceed grid_min on every axis");
  }
}

glm::mat4 reversed_z_projection(const glm::mat4& gl, float n, float f, bool ortho) {
  // glm is column-major: m[col][row]. Keep rows 0, 1 and 3; rebuild row 2 so that depth is 1 at
  // the near plane and 0 at the far plane (glClipControl ZERO_TO_ONE, GL_GREATER).
  glm::mat4 p = gl;
  if (ortho) {
    p[0][2] = 0.0f;
    p[1][2] = 0.0f;
    p[2][2] = 1.0f / (f - n);
    p[3][2] = f / (f - n);
  } else {
    p[0][2] = 0.0f;
    p[1][2] = 0.0f;
    p[2][2] = n / (f - n);
    p[3][2] = n * f / (f - n);
  }
  return p;
}

LightFrustum light_frustum(const Light& l, const glm::vec3& lo, const glm::vec3& hi) {
  LightFrustum out;
  glm::vec3 fwd = glm::normalize(l.direction);
  glm::vec3 up = std::abs(fwd.z) < 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  glm::mat3 frame;
  if (int face = light_face(l, frame)) {
    // A face of a cube or hemicube: its square is the frame's, so that the region the face owns
    // (lighting.glsl) is what its shadow map sees.
    const int k = std::abs(face) - 1;
    fwd = face > 0 ? frame[k] : -frame[k];
    up = frame[(k + 1) % 3];
  }
  glm::vec3 corners[8];
  for (int i = 0; i < 8; ++i)
    corners[i] = glm::vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  glm::vec3 center = 0.5f * (lo + hi);
  float radius = std::max(0.5f * glm::length(hi - lo), 1e-4f);
  if (l.distant) {
    // An orthographic "spot at infinity" covering the scene's bounding sphere.
    float e = std::max(l.ortho_extent, radius);
    glm::vec3 eye = center - fwd * (radius * 1.01f + 1e-3f);
    glm::mat4 view = glm::lookAt(eye, center, up);
    float n = 0.0f, f = 2.0f * radius * 1.01f + 2e-3f;
    glm::mat4 proj(1.0f);
    proj[0][0] = 1.0f / e;
    proj[1][1] = 1.0f / e;
    proj = reversed_z_projection(proj, n, f, true);
    out.view_proj = proj * view;
    out.near_plane = n;
    out.far_plane = f;
    out.half_size = e;
    return out;
  }
  // Depth range fitted to the scene along the light's axis, so precision is spent where geometry is.
  float tmax = 0.0f;
  for (const auto& c : corners) tmax = std::max(tmax, glm::dot(c - l.position, fwd));
  float f = std::max(tmax * 1.01f, 1e-3f);
  float tmin = f;
  for (const auto& c : corners) tmin = std::min(tmin, glm::dot(c - l.position, fwd));
  // Near plane: in front of the nearest geometry, never tighter than 1e-4 of the range.
  float n = std::max(std::min(tmin * 0.99f, f * 0.5f), f * 1e-4f);
  glm::mat4 view = glm::lookAt(l.position, l.position + fwd, up);
  glm::mat4 proj = glm::perspective(l.fov, 1.0f, n, f);
  proj = reversed_z_projection(proj, n, f, false);
  out.view_proj = proj * view;
  out.near_plane = n;
  out.far_plane = f;
  out.half_size = std::tan(0.5f * l.fov);
  return out;
}

}  // namespace vct
