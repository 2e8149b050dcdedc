// vct_native: the Python face of the renderer (docs/native-api.md). numpy arrays in, copied into the
// scene model; every GL call runs on the module's own render thread.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <chrono>
#include <cstring>
#include <future>
#include <tuple>
#include <memory>

#include "host_pool.h"
#include "render_thread.h"
#include "renderer.h"
#include "scene_io.h"

namespace py = pybind11;
using namespace vct;

namespace {

glm::vec3 to_vec3(const py::handle& o, const char* what) {
  auto seq = py::cast<std::vector<float>>(o);
  if (seq.size() != 3) throw py::value_error(std::string(what) + " must have 3 components");
  return {seq[0], seq[1], seq[2]};
}

py::tuple from_vec3(const glm::vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

glm::mat4 to_mat4(const py::handle& o, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw py::value_error(std::string(what) + " must be a 4x4 matrix");
  glm::mat4 m(1.0f);
  auto r = a.unchecked<2>();
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) m[col][row] = static_cast<float>(r(row, col));
  return m;
}

py::array_t<double> from_mat4(const glm::mat4& m) {
  py::array_t<double> a({4, 4});
  auto w = a.mutable_unchecked<2>();
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) w(row, col) = m[col][row];
  return a;
}

template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> as_array(const py::handle& o, int cols,
                                                                    const char* what) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw py::value_error(std::string(what) + " must be a numeric array");
  if (cols > 0 && !(a.ndim() == 2 && a.shape(1) == cols) && !(a.ndim() == 1 && a.shape(0) == 0))
    throw py::value_error(std::string(what) + " must have shape [N, " + std::to_string(cols) + "]");
  if (cols == 0 && a.ndim() != 1) throw py::value_error(std::string(what) + " must be 1-D");
  return a;
}

// An image array's shape: [H, W, 4] or [H, W, 3], at most 16384 a side. Sets t's size and
// returns the channel count.
size_t image_shape(const py::array& a, Texture& t, const char* what, const char* kind) {
  if (!a || a.ndim() != 3 || (a.shape(2) != 4 && a.shape(2) != 3) || a.shape(0) < 1 || a.shape(1) < 1)
    throw py::value_error(std::string(what) + " must be " + kind + " [H, W, 4] (or [H, W, 3])");
  if (a.shape(0) > 16384 || a.shape(1) > 16384)
    throw py::value_error(std::string(what) + " is larger than 16384 pixels");
  t.height = static_cast<int>(a.shape(0));
  t.width = static_cast<int>(a.shape(1));
  return static_cast<size_t>(a.shape(2));
}

// uint8 arrays are kept as bytes (one copy, no conversion); anything else becomes float.
Texture to_texture(const py::object& o, bool srgb, const char* what) {
  Texture t;
  if (o.is_none()) return t;
  t.srgb = srgb;
  if (py::isinstance<py::array_t<uint8_t>>(o)) {
    auto a = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(o);
    const size_t c = image_shape(a, t, what, "an array");
    const size_t n = static_cast<size_t>(t.width) * t.height;
    const uint8_t* src = a.data();
    std::vector<uint8_t> bytes;
    if (c == 4) {
      bytes.assign(src, src + n * 4);
    } else {
      bytes.resize(n * 4);
      for (size_t i = 0; i < n; ++i) {
        for (size_t k = 0; k < 3; ++k) bytes[i * 4 + k] = src[i * 3 + k];
        bytes[i * 4 + 3] = 255;
      }
    }
    t.bytes = std::move(bytes);
    return t;
  }
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
  const size_t c = image_shape(a, t, what, "a uint8 or float array");
  const size_t n = static_cast<size_t>(t.width) * t.height;
  std::vector<float> rgba(n * 4);
  const float* src = a.data();
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < 4; ++k) rgba[i * 4 + k] = k < c ? src[i * c + k] : 1.0f;
  t.rgba = std::move(rgba);
  return t;
}

// The Python Scene: the model plus a revision bumped on every change.
// Copy-on-write: a render in flight (render_async) holds the model it was started with; a change
// while it runs first copies the model (keeping its id and revision), so the render never sees a
// half-made edit and Python never waits for it.
struct PyScene {
  std::shared_ptr<Scene> scene = std::make_shared<Scene>();
  Scene& mut() {
    if (scene.use_count() > 1) scene = std::make_shared<Scene>(*scene);
    return *scene;
  }
  void touch() { ++mut().revision; }
};

// Scene.add_mesh's arrays as a validated Mesh with a fresh revision.
Mesh to_mesh(py::object positions, py::object normals, py::object uvs, py::object indices,
             py::object material_ids, size_t material_count) {
  auto p = as_array<float>(positions, 3, "positions");
  auto n = as_array<float>(normals, 3, "normals");
  auto uv = as_array<float>(uvs, 2, "uvs");
  auto idx = as_array<int64_t>(indices, 3, "indices");
  auto mid = as_array<int32_t>(material_ids, 0, "material_ids");
  Mesh mesh;
  const size_t nv = p.ndim() == 2 ? static_cast<size_t>(p.shape(0)) : 0;
  const size_t nn = n.ndim() == 2 ? static_cast<size_t>(n.shape(0)) : 0;
  const size_t nuv = uv.ndim() == 2 ? static_cast<size_t>(uv.shape(0)) : 0;
  const size_t nt = idx.ndim() == 2 ? static_cast<size_t>(idx.shape(0)) : 0;
  mesh.positions.resize(nv);
  std::memcpy(mesh.positions.data(), p.data(), nv * sizeof(glm::vec3));
  mesh.normals.resize(nn);
  std::memcpy(mesh.normals.data(), n.data(), nn * sizeof(glm::vec3));
  mesh.uvs.resize(nuv);
  if (nuv) std::memcpy(mesh.uvs.data(), uv.data(), nuv * sizeof(glm::vec2));
  mesh.triangles.resize(nt);
  const int64_t* ip = idx.data();
  for (size_t i = 0; i < nt * 3; ++i) {
    if (ip[i] < 0 || ip[i] >= static_cast<int64_t>(nv))
      throw py::value_error("add_mesh: index " + std::to_string(ip[i]) + " at triangle " +
                            std::to_string(i / 3) + " is outside 0.." + std::to_string(nv ? nv - 1 : 0));
    (&mesh.triangles[i / 3].x)[i % 3] = static_cast<uint32_t>(ip[i]);
  }
  mesh.material_ids.assign(mid.data(), mid.data() + mid.shape(0));
  validate(mesh, material_count);
  mesh.revision = Scene::next_revision();
  return mesh;
}

const Instance& instance_get(const PyScene& s, int id, const char* what) {
  if (id < 0 || id >= static_cast<int>(s.scene->instances.size()))
    throw py::index_error(std::string(what) + ": no instance " + std::to_string(id));
  return s.scene->instances[static_cast<size_t>(id)];
}

// An instance to change: the scene is copied first if a render in flight holds it.
Instance& instance_at(PyScene& s, int id, const char* what) {
  instance_get(s, id, what);
  return s.mut().instances[static_cast<size_t>(id)];
}

struct PyRenderer {
  std::unique_ptr<RenderThread> thread;
  std::unique_ptr<Renderer> renderer;
  std::future<RenderResult> in_flight;  // render_async's frame, until poll() or wait() takes it

  PyRenderer() {
    py::gil_scoped_release release;
    thread = std::make_unique<RenderThread>();
    thread->run([this] { renderer = std::make_unique<Renderer>(); });
  }
  ~PyRenderer() {
    if (thread) {
      py::gil_scoped_release release;
      thread->run([this] { renderer.reset(); });  // GL objects die on the thread that owns them
      thread.reset();
    }
  }
};

const char* filter_name(ShadowFilter f) {
  switch (f) {
    case ShadowFilter::None: return "none";
    case ShadowFilter::Pcf: return "pcf";
    default: return "pcss";
  }
}
ShadowFilter parse_filter(const std::string& s) {
  if (s == "none") return ShadowFilter::None;
  if (s == "pcf") return ShadowFilter::Pcf;
  if (s == "pcss") return ShadowFilter::Pcss;
  throw py::value_error("shadow_filter must be 'none', 'pcf' or 'pcss', not '" + s + "'");
}
template <class E>
struct EnumNames {
  std::vector<std::pair<E, const char*>> names;
  const char* what;
  const char* name(E v) const {
    for (const auto& [e, n] : names)
      if (e == v) return n;
    return names.front().second;
  }
  E parse(const std::string& s) const {
    std::string all;
    for (const auto& [e, n] : names) {
      if (s == n) return e;
      all += std::string(all.empty() ? "" : ", ") + n;
    }
    throw py::value_error(std::string(what) + " must be one of " + all + "; not '" + s + "'");
  }
};
const EnumNames<DebugView> kViews{{{DebugView::Full, "full"}, {DebugView::Direct, "direct"},
                                   {DebugView::Albedo, "albedo"}, {DebugView::Normal, "normal"},
                                   {DebugView::Depth, "depth"}, {DebugView::AmbientOcclusion, "ao"},
                                   {DebugView::IndirectDiffuse, "indirect_diffuse"},
                                   {DebugView::IndirectSpecular, "indirect_specular"},
                                   {DebugView::VoxelOpacity, "voxel_opacity"},
                                   {DebugView::VoxelEmittance, "voxel_emittance"},
                                   {DebugView::VoxelNormal, "voxel_normal"}},
                                  "debug_view"};
const EnumNames<EmittanceMode> kEmittance{{{EmittanceMode::Ldr, "ldr"}, {EmittanceMode::Chdr, "chdr"},
                                           {EmittanceMode::Hdr, "hdr"}},
                                          "emittance_mode"};
const EnumNames<RasterMode> kRaster{{{RasterMode::Off, "off"}, {RasterMode::Software, "software"},
                                     {RasterMode::Hardware, "hardware"}},
                                    "raster_mode"};

// A std::vector's memory as a numpy array that owns it; freed, it goes back to the read-back's
// HostPool (host_pool.h).
template <class T>
py::array owning_array(std::vector<T>&& v, const std::vector<py::ssize_t>& shape, const py::dtype& dtype) {
  auto* owner = new std::vector<T>(std::move(v));
  py::capsule base(owner, [](void* p) {
    auto* vec = static_cast<std::vector<T>*>(p);
    HostPool<T>::instance().give(std::move(*vec));
    delete vec;
  });
  return py::array(dtype, shape, owner->data(), base);
}

// render()'s answer: (image [H, W, 4] float32 or float16, stats dict).
py::tuple to_python(RenderResult&& res) {
  // The image's memory is handed to numpy (no copy).
  const std::vector<py::ssize_t> shape{res.height, res.width, 4};
  py::array img = res.rgba_half.empty() ? owning_array(std::move(res.rgba), shape, py::dtype::of<float>())
                                        : owning_array(std::move(res.rgba_half), shape, py::dtype("float16"));
  py::dict pass_images;
  for (const RenderPassInfo& info : kRenderPasses) {
    auto it = res.passes.find(info.name);
    if (it == res.passes.end()) continue;
    py::array_t<float> a({res.height, res.width, info.channels});
    std::memcpy(a.mutable_data(), it->second.data(), it->second.size() * sizeof(float));
    pass_images[info.name] = a;
  }
  py::dict stats;
  stats["passes"] = pass_images;
  stats["timings_ms"] = res.timings_ms;
  stats["median_gpu_ms"] = res.median_gpu_ms;
  stats["cpu_ms"] = res.cpu_ms;
  stats["memory_bytes"] = res.memory_bytes;
  stats["triangles"] = res.triangles;
  stats["lights"] = res.lights;
  stats["shadow_maps"] = res.shadow_maps;
  stats["uploaded"] = res.uploaded;
  stats["mesh_uploads"] = res.mesh_uploads;
  stats["uploaded_bytes"] = res.uploaded_bytes;
  stats["transform_updates"] = res.transform_updates;
  stats["instances_culled"] = res.instances_culled;
  stats["materials_uploaded"] = res.materials_uploaded;
  stats["instances"] = res.instances;
  stats["voxelized"] = res.voxelized;
  stats["shadows_drawn"] = res.shadows_drawn;
  stats["rasterized"] = res.rasterized;
  stats["gbuffer_drawn"] = res.gbuffer_drawn;
  stats["gathered"] = res.gathered;
  stats["voxel_triangles"] = res.voxel_triangles;
  stats["relit"] = res.relit;
  stats["converged"] = res.converged;
  stats["bounces_done"] = res.bounces_done;
  stats["voxel_dims"] = py::make_tuple(res.voxel_dims.x, res.voxel_dims.y, res.voxel_dims.z);
  stats["voxel_size"] = res.voxel_size;
  stats["warnings"] = res.warnings;
  stats["nonfinite_pixels"] = res.nonfinite_pixels;
  if (!res.samples.empty()) stats["samples"] = res.samples;
  stats["shadow_map_size"] = res.shadow_map_size;
  stats["shadowless_lights"] = res.shadowless;
  return py::make_tuple(img, stats);
}

}  // namespace

PYBIND11_MODULE(vct_native, m) {
  m.doc() = "VCT renderer core (voxel cone tracing, OpenGL 4.5 through EGL)";
  static py::exception<ContextError> context_error(m, "ContextError", PyExc_RuntimeError);
  py::register_exception<ShaderError>(m, "ShaderError", PyExc_RuntimeError);
  py::register_exception<Cancelled>(m, "Cancelled", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ContextError& e) {
      context_error(e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  {
    py::list passes;  // (name, channels) of every render pass render() can return, in order
    for (const RenderPassInfo& info : kRenderPasses) passes.append(py::make_tuple(info.name, info.channels));
    m.attr("RENDER_PASSES") = py::tuple(passes);
  }

  py::class_<Material>(m, "Material")
      .def(py::init([](py::object kd, py::object ks, float ns, float f0, py::object emission,
                       py::object base_color_texture, bool base_color_srgb,
                       py::object specular_texture, py::object normal_texture,
                       float normal_strength, py::object params_texture, int params_channels,
                       float alpha, float alpha_threshold, py::object uv_transform) {
             Material mat;
             mat.kd = to_vec3(kd, "kd");
             mat.ks = to_vec3(ks, "ks");
             mat.emission = to_vec3(emission, "emission");
             if (!std::isfinite(ns) || !std::isfinite(f0) || !std::isfinite(normal_strength))
               throw py::value_error("Material: ns, f0 and normal_strength must be finite");
             for (const glm::vec3* v : {&mat.kd, &mat.ks, &mat.emission})
               if (!std::isfinite(v->x) || !std::isfinite(v->y) || !std::isfinite(v->z))
                 throw py::value_error("Material: colours must be finite");
             mat.ns = ns;
             mat.f0 = f0;
             mat.base_color = to_texture(base_color_texture, base_color_srgb, "base_color_texture");
             mat.specular = to_texture(specular_texture, false, "specular_texture");
             mat.normal_map = to_texture(normal_texture, false, "normal_texture");
             mat.normal_strength = normal_strength;
             if (!std::isfinite(alpha) || !std::isfinite(alpha_threshold))
               throw py::value_error("Material: alpha and alpha_threshold must be finite");
             if (params_channels < 0 || params_channels > 7)
               throw py::value_error("Material: params_channels must be a combination of "
                                     "PARAM_ROUGHNESS, PARAM_METALLIC and PARAM_ALPHA (0..7)");
             mat.params = to_texture(params_texture, false, "params_texture");
             mat.params_channels = mat.params.empty() ? 0 : params_channels;
             if (!mat.params.empty() && params_channels == 0)
               throw py::value_error("Material: params_texture given without params_channels");
             mat.alpha = alpha;
             mat.alpha_threshold = alpha_threshold;
             if (!uv_transform.is_none()) {
               auto rows = uv_transform.cast<std::vector<std::vector<float>>>();
               if (rows.size() != 2 || rows[0].size() != 3 || rows[1].size() != 3)
                 throw py::value_error("Material: uv_transform must be ((a, b, tx), (c, d, ty))");
               for (const auto& row : rows)
                 for (float v : row)
                   if (!std::isfinite(v)) throw py::value_error("Material: uv_transform must be finite");
               mat.uv_u = glm::vec3(rows[0][0], rows[0][1], rows[0][2]);
               mat.uv_v = glm::vec3(rows[1][0], rows[1][1], rows[1][2]);
             }
             return mat;
           }),
           py::arg("kd") = py::make_tuple(0.8, 0.8, 0.8), py::arg("ks") = py::make_tuple(1, 1, 1),
           py::arg("ns") = 32.0f, py::arg("f0") = 0.04f,
           py::arg("emission") = py::make_tuple(0, 0, 0), py::arg("base_color_texture") = py::none(),
           py::arg("base_color_srgb") = false, py::arg("specular_texture") = py::none(),
           py::arg("normal_texture") = py::none(), py::arg("normal_strength") = 1.0f,
           py::arg("params_texture") = py::none(), py::arg("params_channels") = 0,
           py::arg("alpha") = 1.0f, py::arg("alpha_threshold") = -1.0f, py::arg("uv_transform") = py::none())
      .def_property_readonly("kd", [](const Material& s) { return from_vec3(s.kd); })
      .def_property_readonly("ks", [](const Material& s) { return from_vec3(s.ks); })
      .def_readonly("ns", &Material::ns)
      .def_readonly("f0", &Material::f0)
      .def_property_readonly("emission", [](const Material& s) { return from_vec3(s.emission); })
      .def_readonly("params_channels", &Material::params_channels)
      .def_readonly("alpha", &Material::alpha)
      .def_readonly("alpha_threshold", &Material::alpha_threshold)
      .def_property_readonly("uv_transform", [](const Material& s) {
        return py::make_tuple(py::make_tuple(s.uv_u.x, s.uv_u.y, s.uv_u.z), py::make_tuple(s.uv_v.x, s.uv_v.y, s.uv_v.z));
      });
  m.attr("PARAM_ROUGHNESS") = Material::kParamRoughness;
  m.attr("PARAM_METALLIC") = Material::kParamMetallic;
  m.attr("PARAM_ALPHA") = Material::kParamAlpha;

  py::class_<Light>(m, "Light")
      .def(py::init([](py::object position, py::object direction, py::object intensity, float fov,
                       float cone_cos, float cone_smooth, py::object profile_axis,
                       float profile_power, float radius, bool distant, float ortho_extent,
                       bool cast_shadow, py::object frame) {
             Light l;
             l.position = to_vec3(position, "position");
             l.direction = to_vec3(direction, "direction");
             l.intensity = to_vec3(intensity, "intensity");
             l.profile_axis = profile_axis.is_none() ? l.direction : to_vec3(profile_axis, "profile_axis");
             l.fov = fov;
             l.cone_cos = cone_cos;
             l.cone_smooth = cone_smooth;
             l.profile_power = profile_power;
             l.radius = radius;
             l.distant = distant;
             l.ortho_extent = ortho_extent;
             l.cast_shadow = cast_shadow;
             if (!frame.is_none()) {
               auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(frame);
               if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
                 throw py::value_error("frame must be a 3x3 matrix (rows: the x, y, z axes) or None");
               auto r = a.unchecked<2>();
               for (int axis = 0; axis < 3; ++axis)
                 l.frame[axis] = glm::vec3(static_cast<float>(r(axis, 0)), static_cast<float>(r(axis, 1)),
                                           static_cast<float>(r(axis, 2)));
             }
             validate(l);
             return l;
           }),
           py::arg("position") = py::make_tuple(0, 0, 0),
           py::arg("direction") = py::make_tuple(0, 0, -1),
           py::arg("intensity") = py::make_tuple(1, 1, 1), py::arg("fov") = 1.5707964f,
           py::arg("cone_cos") = -2.0f, py::arg("cone_smooth") = 0.0f,
           py::arg("profile_axis") = py::none(), py::arg("profile_power") = 0.0f,
           py::arg("radius") = 0.0f, py::arg("distant") = false, py::arg("ortho_extent") = 1.0f,
           py::arg("cast_shadow") = true, py::arg("frame") = py::none())
      .def_property_readonly("position", [](const Light& l) { return from_vec3(l.position); })
      .def_property_readonly("frame", [](const Light& l) -> py::object {
        if (l.frame == glm::mat3(0.0f)) return py::none();
        return py::make_tuple(from_vec3(l.frame[0]), from_vec3(l.frame[1]), from_vec3(l.frame[2]));
      })
      .def_property_readonly("direction", [](const Light& l) { return from_vec3(l.direction); })
      .def_property_readonly("intensity", [](const Light& l) { return from_vec3(l.intensity); })
      .def_property_readonly("profile_axis", [](const Light& l) { return from_vec3(l.profile_axis); })
      .def_readonly("fov", &Light::fov)
      .def_readonly("cone_cos", &Light::cone_cos)
      .def_readonly("cone_smooth", &Light::cone_smooth)
      .def_readonly("profile_power", &Light::profile_power)
      .def_readonly("radius", &Light::radius)
      .def_readonly("distant", &Light::distant)
      .def_readonly("ortho_extent", &Light::ortho_extent)
      .def_readonly("cast_shadow", &Light::cast_shadow);

  py::class_<Camera>(m, "Camera")
      .def(py::init([](py::object view, py::object projection, float near_plane, float far_plane,
                       bool ortho) {
             Camera c;
             c.view = to_mat4(view, "view");
             c.projection = to_mat4(projection, "projection");
             c.near_plane = near_plane;
             c.far_plane = far_plane;
             c.ortho = ortho;
             validate(c);
             return c;
           }),
           py::arg("view"), py::arg("projection"), py::arg("near") = 0.1f, py::arg("far") = 100.0f,
           py::arg("ortho") = false)
      .def_property_readonly("view", [](const Camera& c) { return from_mat4(c.view); })
      .def_property_readonly("projection", [](const Camera& c) { return from_mat4(c.projection); })
      .def_readonly("near", &Camera::near_plane)
      .def_readonly("far", &Camera::far_plane)
      .def_readonly("ortho", &Camera::ortho);

  py::class_<Settings>(m, "Settings")
      .def(py::init<>())
      .def_readwrite("shadow_map_size", &Settings::shadow_map_size)
      .def_property(
          "shadow_filter", [](const Settings& s) { return filter_name(s.shadow_filter); },
          [](Settings& s, const std::string& v) { s.shadow_filter = parse_filter(v); })
      .def_readwrite("pcss_light_size_scale", &Settings::pcss_light_size_scale)
      .def_readwrite("shadow_bias_constant", &Settings::shadow_bias_constant)
      .def_readwrite("shadow_bias_normal", &Settings::shadow_bias_normal)
      .def_readwrite("normal_mapping", &Settings::normal_mapping)
      .def_property(
          "debug_view", [](const Settings& s) { return kViews.name(s.debug_view); },
          [](Settings& s, const std::string& v) { s.debug_view = kViews.parse(v); })
      .def_readwrite("film_transparent", &Settings::film_transparent)
      .def_readwrite("gi", &Settings::gi)
      .def_readwrite("voxel_resolution", &Settings::voxel_resolution)
      .def_readwrite("grid_override", &Settings::grid_override)
      .def_readwrite("animation_grid", &Settings::animation_grid)
      .def_readwrite("keep_grid", &Settings::keep_grid)
      .def_property(
          "grid_min", [](const Settings& s) { return from_vec3(s.grid_min); },
          [](Settings& s, py::object v) { s.grid_min = to_vec3(v, "grid_min"); })
      .def_property(
          "grid_max", [](const Settings& s) { return from_vec3(s.grid_max); },
          [](Settings& s, py::object v) { s.grid_max = to_vec3(v, "grid_max"); })
      .def_property(
          "emittance_mode", [](const Settings& s) { return kEmittance.name(s.emittance_mode); },
          [](Settings& s, const std::string& v) { s.emittance_mode = kEmittance.parse(v); })
      .def_property(
          "raster_mode", [](const Settings& s) { return kRaster.name(s.raster_mode); },
          [](Settings& s, const std::string& v) { s.raster_mode = kRaster.parse(v); })
      .def_readwrite("indirect_diffuse", &Settings::indirect_diffuse)
      .def_readwrite("indirect_specular", &Settings::indirect_specular)
      .def_readwrite("ambient_occlusion", &Settings::ambient_occlusion)
      .def_readwrite("near_field_occlusion", &Settings::near_field_occlusion)
      .def_readwrite("diffuse_cones", &Settings::diffuse_cones)
      .def_readwrite("bounces", &Settings::bounces)
      .def_readwrite("step_scale", &Settings::step_scale)
      .def_readwrite("opacity_threshold", &Settings::opacity_threshold)
      .def_readwrite("mip_bias", &Settings::mip_bias)
      .def_readwrite("max_distance", &Settings::max_distance)
      .def_readwrite("specular_aperture_max", &Settings::specular_aperture_max)
      .def_readwrite("ao_distance_scale", &Settings::ao_distance_scale)
      .def_readwrite("voxel_debug_mip", &Settings::voxel_debug_mip)
      .def_readwrite("progressive", &Settings::progressive)
      .def_readwrite("gi_subsample", &Settings::gi_subsample)
      .def_readwrite("gi_subsample_min_rows", &Settings::gi_subsample_min_rows)
      .def_readwrite("voxel_lod_error", &Settings::voxel_lod_error)
      .def_readwrite("hud", &Settings::hud);

  py::class_<PyScene>(m, "Scene")
      .def(py::init<>())
      .def("add_material",
           [](PyScene& s, const Material& mat) {
             Scene& scene = s.mut();
             scene.materials.push_back(mat);
             ++scene.material_revision;
             s.touch();
             return static_cast<int>(s.scene->materials.size()) - 1;
           })
      .def(
          "add_mesh",
          [](PyScene& s, py::object positions, py::object normals, py::object uvs, py::object indices,
             py::object material_ids, py::object transform, bool instance) {
            Mesh mesh = to_mesh(positions, normals, uvs, indices, material_ids, s.scene->materials.size());
            Instance inst;
            inst.mesh = static_cast<uint32_t>(s.scene->meshes.size());
            if (!transform.is_none()) inst.transform = to_mat4(transform, "transform");
            if (instance) validate(inst.transform, mesh);
            s.mut().meshes.push_back(std::move(mesh));
            if (instance) {
              s.mut().instances.push_back(inst);
              ++s.scene->instance_revision;
            }
            s.touch();
            return static_cast<int>(s.scene->meshes.size()) - 1;
          },
          py::arg("positions"), py::arg("normals"), py::arg("uvs"), py::arg("indices"),
          py::arg("material_ids"), py::arg("transform") = py::none(), py::arg("instance") = true,
          "Adds a mesh (object space) and, unless `instance` is False, one instance of it at\n"
          "`transform` (4x4 object -> world, identity if None); returns the mesh id. That instance's\n"
          "id is instance_count - 1.")
      .def(
          "replace_mesh",
          [](PyScene& s, int id, py::object positions, py::object normals, py::object uvs, py::object indices,
             py::object material_ids) {
            if (id < 0 || id >= static_cast<int>(s.scene->meshes.size()))
              throw py::index_error("replace_mesh: no mesh " + std::to_string(id));
            Mesh mesh = to_mesh(positions, normals, uvs, indices, material_ids, s.scene->materials.size());
            for (const Instance& in : s.scene->instances)
              if (in.mesh == static_cast<uint32_t>(id)) validate(in.transform, mesh);
            s.mut().meshes[static_cast<size_t>(id)] = std::move(mesh);
            s.touch();
          },
          py::arg("mesh"), py::arg("positions"), py::arg("normals"), py::arg("uvs"), py::arg("indices"),
          py::arg("material_ids"),
          "Replaces mesh `mesh`'s geometry (every instance of it draws the new one): the renderer\n"
          "uploads this mesh alone.")
      .def(
          "add_instance",
          [](PyScene& s, int mesh, py::object transform) {
            if (mesh < 0 || mesh >= static_cast<int>(s.scene->meshes.size()))
              throw py::index_error("add_instance: no mesh " + std::to_string(mesh));
            Instance inst;
            inst.mesh = static_cast<uint32_t>(mesh);
            inst.transform = to_mat4(transform, "transform");
            validate(inst.transform, s.scene->meshes[static_cast<size_t>(mesh)]);
            Scene& scene = s.mut();
            scene.instances.push_back(inst);
            ++scene.instance_revision;
            s.touch();
            return static_cast<int>(scene.instances.size()) - 1;
          },
          py::arg("mesh"), py::arg("transform"),
          "Draws mesh `mesh` once more at `transform` (4x4 object -> world); returns the instance id.\n"
          "The mesh is uploaded once however many instances draw it.")
      .def(
          "set_instance_transform",
          [](PyScene& s, int id, py::object transform) {
            Instance& inst = instance_at(s, id, "set_instance_transform");
            glm::mat4 m = to_mat4(transform, "transform");
            validate(m, s.scene->meshes[inst.mesh]);
            inst.transform = m;
            ++s.scene->instance_revision;
            s.touch();
          },
          py::arg("instance"), py::arg("transform"),
          "Moves an instance: the renderer re-uploads the instances' matrices, no mesh.")
      .def(
          "set_instance_mesh",
          [](PyScene& s, int id, int mesh) {
            Instance& inst = instance_at(s, id, "set_instance_mesh");
            if (mesh < 0 || mesh >= static_cast<int>(s.scene->meshes.size()))
              throw py::index_error("set_instance_mesh: no mesh " + std::to_string(mesh));
            validate(inst.transform, s.scene->meshes[static_cast<size_t>(mesh)]);
            inst.mesh = static_cast<uint32_t>(mesh);
            ++s.scene->instance_revision;
            s.touch();
          },
          py::arg("instance"), py::arg("mesh"), "Makes an instance draw another mesh (no upload).")
      .def(
          "set_instance_visible",
          [](PyScene& s, int id, bool visible) {
            Instance& inst = instance_at(s, id, "set_instance_visible");
            if (inst.visible == visible) return;
            inst.visible = visible;
            ++s.scene->instance_revision;
            s.touch();
          },
          py::arg("instance"), py::arg("visible"),
          "Hides (or shows again) an instance: a hidden one is not drawn nor in the bounds.")
      .def_property_readonly("instance_count", [](const PyScene& s) { return s.scene->instances.size(); })
      .def("instance",
           [](const PyScene& s, int id) {
             const Instance& inst = instance_get(s, id, "instance");
             return py::make_tuple(inst.mesh, from_mat4(inst.transform), inst.visible);
           },
           py::arg("instance"), "(mesh id, 4x4 transform, visible) of an instance.")
      .def("set_material",
           [](PyScene& s, int id, const Material& mat) {
             if (id < 0 || id >= static_cast<int>(s.scene->materials.size()))
               throw py::index_error("set_material: no material " + std::to_string(id));
             Scene& scene = s.mut();
             scene.materials[static_cast<size_t>(id)] = mat;
             ++scene.material_revision;
             s.touch();
           },
           py::arg("index"), py::arg("material"),
           "Replaces material `index`: the renderer re-uploads the materials, no mesh.")
      .def("add_light",
           [](PyScene& s, const Light& l, const std::string& name) {
             validate(l);
             s.mut().lights.push_back(l);  // lights are re-sent every frame: no re-upload needed
             s.mut().light_names.resize(s.scene->lights.size() - 1);
             s.mut().light_names.push_back(name);
             return static_cast<int>(s.scene->lights.size()) - 1;
           },
           py::arg("light"), py::arg("name") = "",
           "Adds one light frustum; `name` (the Blender light's) names it in warnings, and frusta\n"
           "with the same name and position count as one light (a point light's six).")
      .def("clear_lights", [](PyScene& s) {
        s.mut().lights.clear();
        s.mut().light_names.clear();
      })
      .def_property(
          "world_color", [](const PyScene& s) { return from_vec3(s.scene->world_color); },
          [](PyScene& s, py::object v) {
            glm::vec3 c = to_vec3(v, "world_color");
            if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
              throw py::value_error("world_color must be finite");
            s.mut().world_color = c;
          })
      .def_property(
          "environment_image",
          [](const PyScene& s) -> py::object {
            const Texture& t = s.scene->environment.image;
            if (t.empty()) return py::none();
            return py::make_tuple(t.width, t.height);
          },
          [](PyScene& s, py::object o) {
            Environment& env = s.mut().environment;
            if (o.is_none()) {
              env.image = Texture{};
            } else {
              auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
              if (!a) throw py::value_error("environment_image must be a float array [H, W, 3 or 4]");
              env.image = to_texture(a, false, "environment_image");
            }
            ++env.revision;  // the renderer rebuilds its cube map (rotation and strength do not)
          },
          "The World's equirectangular image: float [H, W, 3 or 4], linear, row 0 = bottom (Blender's\n"
          "convention); None for none. Reads back as (width, height) or None. Alpha in [0, 1): the\n"
          "fraction of the texel's radiance the lighting (cones, AO) keeps, the rest being a light's\n"
          "(the sun taken out of the image); the camera background shows the whole. Other alpha: 1.")
      .def_property(
          "environment_rotation",
          [](const PyScene& s) { return from_mat4(glm::mat4(s.scene->environment.rotation)); },
          [](PyScene& s, py::object o) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
            if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
              throw py::value_error("environment_rotation must be a 3x3 matrix");
            glm::mat3 m(1.0f);
            auto r = a.unchecked<2>();
            for (int row = 0; row < 3; ++row)
              for (int col = 0; col < 3; ++col) {
                if (!std::isfinite(r(row, col))) throw py::value_error("environment_rotation must be finite");
                m[col][row] = static_cast<float>(r(row, col));
              }
            s.mut().environment.rotation = m;
          },
          "World direction -> image direction (the Mapping node); reads back as 4x4.")
      .def_property(
          "environment_strength", [](const PyScene& s) { return s.scene->environment.strength; },
          [](PyScene& s, float v) {
            if (!std::isfinite(v) || v < 0.0f) throw py::value_error("environment_strength must be finite and >= 0");
            s.mut().environment.strength = v;
          })
      .def_property(
          "camera", [](const PyScene& s) { return s.scene->camera; },
          [](PyScene& s, const Camera& c) { s.mut().camera = c; })
      .def_property_readonly("triangle_count", [](const PyScene& s) { return s.scene->triangle_count(); })
      .def_property_readonly("light_count", [](const PyScene& s) { return s.scene->lights.size(); })
      .def_property_readonly("lights", [](const PyScene& s) { return s.scene->lights; })  // copies
      .def_property_readonly("material_count", [](const PyScene& s) { return s.scene->materials.size(); })
      .def_property_readonly("mesh_count", [](const PyScene& s) { return s.scene->meshes.size(); })
      .def("save", [](const PyScene& s, const std::string& path, const Settings& settings) {
             save_scene(path, *s.scene, settings);
           }, py::arg("path"), py::arg("settings"),
           "Writes a binary snapshot for native/tools/vct_bench (benchmarks on machines without Blender).")
      .def_static("load", [](const std::string& path) {
             PyScene s;
             Settings st;
             load_scene(path, *s.scene, st);
             return py::make_tuple(s, st);
           }, py::arg("path"))
      .def("bounds", [](const PyScene& s) -> py::object {
        glm::vec3 lo, hi;
        if (!s.scene->bounds(lo, hi)) return py::none();
        return py::make_tuple(from_vec3(lo), from_vec3(hi));
      });

  py::class_<PyRenderer>(m, "Renderer")
      .def(py::init<>())
      // From any Python thread while render() runs in another: that render raises Cancelled.
      .def("cancel", [](PyRenderer& r) { r.renderer->request_cancel(); })
      .def("info",
           [](PyRenderer& r) {
             py::gil_scoped_release release;
             auto info = r.thread->run([&] { return r.renderer->info(); });
             info["device"] = r.thread->context_description();
             return info;
           })
      .def_property(
          "shadow_memory_budget",
          [](PyRenderer& r) {
            py::gil_scoped_release release;
            return r.thread->run([&] { return r.renderer->shadow_memory_budget(); });
          },
          [](PyRenderer& r, size_t bytes) {
            py::gil_scoped_release release;
            r.thread->run([&] { r.renderer->set_shadow_memory_budget(bytes); });
          },
          "Bytes the shadow maps may take (0: half of the GPU memory free at the first render).\n"
          "Over it, or over GL_MAX_ARRAY_TEXTURE_LAYERS frusta, maps shrink and then the lights\n"
          "lighting the scene least lose their shadows, with a warning in the render stats.")
      .def(
          "render",
          [](PyRenderer& r, PyScene& s, const Settings& settings, int width, int height,
             const std::vector<std::string>& passes, bool half) {
            const uint32_t mask = render_pass_mask(passes);
            RenderResult res;
            std::shared_ptr<Scene> scene = s.scene;
            {
              py::gil_scoped_release release;
              res = r.thread->run([&] { return r.renderer->render(*scene, settings, width, height, mask, half); });
            }
            return to_python(std::move(res));
          },
          py::arg("scene"), py::arg("settings"), py::arg("width"), py::arg("height"),
          py::arg("passes") = std::vector<std::string>{}, py::arg("half") = false,
          "Renders one frame: (image float32 [H, W, 4], stats dict), row 0 = bottom. `passes`: names of\n"
          "render passes to return besides the image (depth, normal, diffuse_direct, diffuse_indirect,\n"
          "diffuse_color, glossy_direct, glossy_indirect, glossy_color, emission, environment, ao) as\n"
          "stats['passes'][name], float32 [H, W, 1 or 3]; they need debug_view 'full'. `half`: the image\n"
          "as float16 (clamped to +-65504), half the bytes to read back (the viewport).")
      .def(
          "render_async",
          [](PyRenderer& r, PyScene& s, const Settings& settings, int width, int height,
             const std::vector<std::string>& passes, bool half) {
            if (r.in_flight.valid())
              throw std::runtime_error("render_async: a frame is in flight; take it with poll() or wait() first");
            const uint32_t mask = render_pass_mask(passes);
            Renderer* renderer = r.renderer.get();
            // The scene as it is now (PyScene copies it on the next change while this runs).
            r.in_flight = r.thread->submit([renderer, scene = s.scene, settings, width, height, mask, half]() mutable {
              std::shared_ptr<Scene> held = std::move(scene);  // released before the result is ready
              return renderer->render(*held, settings, width, height, mask, half);
            });
          },
          py::arg("scene"), py::arg("settings"), py::arg("width"), py::arg("height"),
          py::arg("passes") = std::vector<std::string>{}, py::arg("half") = false,
          "Starts render() on the render thread and returns at once; poll() or wait() takes the frame.\n"
          "Changes to the scene afterwards do not reach this frame. One frame in flight at a time.")
      .def(
          "poll",
          [](PyRenderer& r) -> py::object {
            if (!r.in_flight.valid() ||
                r.in_flight.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
              return py::none();
            RenderResult res = r.in_flight.get();  // rethrows the render's exception
            return to_python(std::move(res));
          },
          "render_async's frame as render() returns it once it is done, else None (also when none is in\n"
          "flight). The render's exception (ValueError, Cancelled) is raised here.")
      .def(
          "wait",
          [](PyRenderer& r) {
            if (!r.in_flight.valid()) throw std::runtime_error("wait: no render_async frame in flight");
            RenderResult res;
            {
              py::gil_scoped_release release;
              r.in_flight.wait();
            }
            res = r.in_flight.get();
            return to_python(std::move(res));
          },
          "Waits for render_async's frame and returns it as render() does.")
      .def_property_readonly(
          "in_flight", [](const PyRenderer& r) { return r.in_flight.valid(); },
          "Whether a render_async frame was started and not yet taken by poll() or wait().")
      .def_property_readonly(
          "ready",
          [](const PyRenderer& r) {
            return r.in_flight.valid() && r.in_flight.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
          },
          "Whether render_async's frame is done (poll() returns it without waiting).")
      .def_property(
          "count_samples",
          [](PyRenderer& r) {
            py::gil_scoped_release release;
            return r.thread->run([&] { return r.renderer->count_samples(); });
          },
          [](PyRenderer& r, bool on) {
            py::gil_scoped_release release;
            r.thread->run([&] { r.renderer->set_count_samples(on); });
          },
          "Benchmarks: the cone-tracing passes' VCT_COUNT_SAMPLES shaders (slower); stats['samples']\n"
          "then holds the 3D texture samples of the frame per pass (docs/native-api.md \"Read-back\").")
      .def_property(
          "debug_poison",
          [](PyRenderer&) { return py::none(); },
          [](PyRenderer& r, const std::vector<std::tuple<int, int, int, int, float>>& rects) {
            std::vector<Renderer::Poison> p;
            for (const auto& [x, y, w, h, v] : rects) p.push_back({x, y, w, h, v});
            py::gil_scoped_release release;
            r.thread->run([&] { r.renderer->set_debug_poison(std::move(p)); });
          },
          "Tests: [(x, y, w, h, value)] rectangles of the image set to value (NaN, Inf) in every channel\n"
          "after shading, before the non-finite clean-up; [] for none. Write-only.")
      .def(
          "read_voxels",
          [](PyRenderer& r, const std::string& what, int mip) {
            std::vector<float> data;
            glm::ivec3 d;
            {
              py::gil_scoped_release release;
              d = r.thread->run([&] { return r.renderer->probes().read_back(r.renderer->voxels(), what, mip, data); });
            }
            // [6 faces][Z][Y][X][4] from the packed [Z][Y][6X][4] layout
            py::array_t<float> a({6, d.z, d.y, d.x, 4});
            float* out = a.mutable_data();
            for (int f = 0; f < 6; ++f)
              for (int z = 0; z < d.z; ++z)
                for (int y = 0; y < d.y; ++y)
                  std::memcpy(out + ((((size_t)f * d.z + z) * d.y + y) * d.x) * 4,
                              data.data() + (((size_t)z * d.y + y) * 6 * d.x + (size_t)f * d.x) * 4,
                              sizeof(float) * 4 * d.x);
            return a;
          },
          py::arg("what") = "radiance", py::arg("mip") = 0,
          "Voxel grid of the last render: 'radiance' (rgb emittance, a opacity), 'opacity' or 'direct',\n"
          "as float32 [6 faces (-x,+x,-y,+y,-z,+z), Z, Y, X, 4].")
      .def(
          "voxel_grid",
          [](PyRenderer& r) {
            auto g = r.renderer->voxels().layout();
            py::dict d;
            d["dims"] = py::make_tuple(g.dims.x, g.dims.y, g.dims.z);
            d["origin"] = from_vec3(g.origin);
            d["voxel_size"] = g.voxel_size;
            d["levels"] = g.levels;
            d["content_lo"] = from_vec3(g.content_lo);  // the part of the grid the scene covers
            d["content_hi"] = from_vec3(g.content_hi);
            return d;
          })
      .def(
          "gather_diffuse",
          [](PyRenderer& r, py::object points, py::object normals) {
            auto o = as_array<float>(points, 3, "points");
            auto d = as_array<float>(normals, 3, "normals");
            if (o.shape(0) != d.shape(0))
              throw py::value_error("gather_diffuse: points and normals need the same length");
            std::vector<glm::vec4> ov, dv;
            for (py::ssize_t i = 0; i < o.shape(0); ++i) {
              glm::vec3 n(d.at(i, 0), d.at(i, 1), d.at(i, 2));
              if (!(glm::length(n) > 1e-6f)) throw py::value_error("gather_diffuse: a normal is zero or NaN");
              ov.emplace_back(o.at(i, 0), o.at(i, 1), o.at(i, 2), 0.0f);
              dv.emplace_back(n, 0.0f);
            }
            std::vector<glm::vec4> res;
            {
              py::gil_scoped_release release;
              res = r.thread->run([&] { return r.renderer->probes().trace(r.renderer->voxels(), ov, dv, 0.0f, true); });
            }
            py::array_t<float> a({static_cast<py::ssize_t>(res.size()), py::ssize_t(4)});
            std::memcpy(a.mutable_data(), res.data(), res.size() * sizeof(glm::vec4));
            return a;
          },
          py::arg("points"), py::arg("normals"),
          "The renderer's diffuse gather (final gather and bounce passes) at surface points with normals,\n"
          "through the last render's voxel grid: [N, 4] cosine-weighted incoming radiance rgb + AO.")
      .def(
          "trace_cones",
          [](PyRenderer& r, py::object origins, py::object dirs, py::object ratios, float max_dist) {
            auto o = as_array<float>(origins, 3, "origins");
            auto d = as_array<float>(dirs, 3, "dirs");
            auto q = as_array<float>(ratios, 0, "ratios");
            if (o.shape(0) != d.shape(0) || o.shape(0) != q.shape(0))
              throw py::value_error("trace_cones: origins, dirs and ratios need the same length");
            std::vector<glm::vec4> ov, dv;
            for (py::ssize_t i = 0; i < o.shape(0); ++i) {
              ov.emplace_back(o.at(i, 0), o.at(i, 1), o.at(i, 2), 0.0f);
              dv.emplace_back(d.at(i, 0), d.at(i, 1), d.at(i, 2), q.at(i));
            }
            std::vector<glm::vec4> res;
            {
              py::gil_scoped_release release;
              res = r.thread->run([&] { return r.renderer->probes().trace(r.renderer->voxels(), ov, dv, max_dist, false); });
            }
            py::array_t<float> a({static_cast<py::ssize_t>(res.size()), py::ssize_t(4)});
            std::memcpy(a.mutable_data(), res.data(), res.size() * sizeof(glm::vec4));
            return a;
          },
          py::arg("origins"), py::arg("dirs"), py::arg("ratios"), py::arg("max_dist"),
          "Traces cones through the last render's voxel grid with the renderer's tracer: [N, 4] rgb + opacity.");
}
