// vct_bench SCENE.vctb [--width W] [--height H] [--frames N] [--voxels R] [--mode ldr|chdr|hdr]
//           [--bounces B] [--raster off|software|hardware] [--cones N] [--gi 0|1] [--revoxelize 0|1]
//           [--step S] [--threshold T] [--shadow none|pcf|pcss] [--shadow-size N] [--specular 0|1]
//           [--near 0|1] [--aperture RAD] [--subsample 1|2|4] [--progressive 0|1] [--light-edit 0|1] [--orbit 0|1]
//           [--lod VOXELS] [--half 0|1] [--texel-rate 0|1] [--triangles N] [--save FILE.npy]
//           [--move-lights 0|1] [--soak N]
// --triangles N scales the snapshot's meshes to about N triangles (drawn, over the instances)
//   before the first frame, for the triangle-scaling plot (docs/performance.md): above the
//   snapshot's count every triangle is split 1 -> 4 (edge midpoints) as often as fits, then the
//   first part of each mesh's triangles once more (T-junctions: for timings, not images); below
//   it each material's triangles are clustered down (meshopt_simplifySloppy). With --soak, every
//   load of the snapshot is scaled so.
// --move-lights 1 shifts every light by +-0.1 mm before every frame: all shadow maps redrawn.
// --save FILE.npy writes the last frame (--soak: of the last render; float32 RGBA, rows bottom-up
//   as read back) as a numpy array, for image comparisons between builds (benchmarks/image_relmse.py).
// --light-edit 1 changes the first light's power before every frame (progressive: re-injection).
// --orbit 1 turns the camera by 0.5 deg before every frame (G-buffer and gather redrawn): each
//   frame's wall time is then camera moved -> pixels in host memory ("camera_to_host_ms").
// --half 1 reads the image back as float16 (the viewport's read-back).
// --texel-rate 1 then renders one more frame (the same work as the timed ones) with the
//   VCT_COUNT_SAMPLES shaders to count the 3D samples per pass, and measures the GPU's sustained
//   trilinear-mip 3D sample rate on a texture of the grid's size and format (docs/performance.md).
// --soak N (issue 10 item 7) instead renders N times as an F12 re-render does: each time the
//   snapshot is loaded again into a new Scene (new meshes, materials and textures: all uploaded,
//   the LOD mesh rebuilt, the scene re-voxelized) and one full frame is rendered. GPU memory in
//   use (GL_NVX_gpu_memory_info: total available - current available; where the extension is
//   missing it says so and only the renderer's own memory_bytes are printed), the process's
//   VmRSS and memory_bytes are printed before the first render and every max(1, N/20) renders,
//   one "soak_sample" JSON line each (flushed: a run killed part-way keeps them), then a summary
//   with the growth from render N/10 (warm-up) to the last.
// Every run prints the wall vs GPU time of the steady frames ("wall_vs_gpu").
// Replays a scene exported from Blender (docs/performance.md): times the context creation, the
// upload and N frames, prints JSON. Runs where Blender is not installed (the GPU server).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <meshoptimizer.h>

#include "host_pool.h"
#include "render_thread.h"
#include "renderer.h"
#include "scene_io.h"

using Clock = std::chrono::steady_clock;
static double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

#ifndef GL_GPU_MEMORY_INFO_TOTAL_AVAILABLE_MEMORY_NVX
#define GL_GPU_MEMORY_INFO_TOTAL_AVAILABLE_MEMORY_NVX 0x9048
#endif
#ifndef GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX
#define GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX 0x9049
#endif

// --soak: one reading of the memory. GPU memory in use, KiB (GL_NVX_gpu_memory_info: total
// available - current available), -1 without the extension; on the render thread.
static long long gpu_used_kib() {
  if (!epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) return -1;
  GLint total = 0, avail = 0;
  glGetIntegerv(GL_GPU_MEMORY_INFO_TOTAL_AVAILABLE_MEMORY_NVX, &total);
  glGetIntegerv(GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX, &avail);
  while (glGetError() != GL_NO_ERROR) {
  }
  return static_cast<long long>(total) - static_cast<long long>(avail);
}
static long long rss_kib() {  // VmRSS of /proc/self/status, -1 where there is none
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  return -1;
}
static size_t sum_bytes(const std::map<std::string, size_t>& m) {
  size_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

namespace {

// Splits triangles [0, count) of the mesh 1 -> 4 at its edges' midpoints (normals renormalized,
// UVs interpolated); the rest are kept. Every split triangle gets its own midpoints: the
// snapshots' meshes split their vertices per corner anyway.
void split_triangles(vct::Mesh& m, size_t count) {
  std::vector<glm::uvec3> out;
  out.reserve(m.triangles.size() + 3 * count);
  std::vector<int32_t> materials;
  const bool has_mat = m.material_ids.size() == m.triangles.size();
  const bool has_uv = m.uvs.size() == m.positions.size();
  const bool has_n = m.normals.size() == m.positions.size();
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const glm::uvec3 tri = m.triangles[t];
    const int32_t mat = has_mat ? m.material_ids[t] : -1;
    if (t >= count) {
      out.push_back(tri);
      if (has_mat) materials.push_back(mat);
      continue;
    }
    uint32_t mid[3];
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = tri[e], b = tri[(e + 1) % 3];
      mid[e] = static_cast<uint32_t>(m.positions.size());
      m.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
      if (has_n) {
        glm::vec3 n = m.normals[a] + m.normals[b];
        float len = glm::length(n);
        m.normals.push_back(len > 1e-12f ? n / len : m.normals[a]);
      }
      if (has_uv) m.uvs.push_back(0.5f * (m.uvs[a] + m.uvs[b]));
    }
    out.push_back({tri.x, mid[0], mid[2]});
    out.push_back({mid[0], tri.y, mid[1]});
    out.push_back({mid[2], mid[1], tri.z});
    out.push_back({mid[0], mid[1], mid[2]});
    if (has_mat) materials.insert(materials.end(), 4, mat);
  }
  m.triangles = std::move(out);
  if (has_mat) m.material_ids = std::move(materials);
}

// Each material's triangles of the mesh clustered down to about `ratio` of them.
void simplify_mesh(vct::Mesh& m, double ratio) {
  std::map<int32_t, std::vector<uint32_t>> groups;
  const bool has_mat = m.material_ids.size() == m.triangles.size();
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    auto& g = groups[has_mat ? m.material_ids[t] : -1];
    for (int k = 0; k < 3; ++k) g.push_back(m.triangles[t][k]);
  }
  std::vector<glm::uvec3> out;
  std::vector<int32_t> materials;
  for (const auto& [mat, in] : groups) {
    const size_t target = std::max<size_t>(3, static_cast<size_t>(in.size() / 3 * ratio) * 3);
    std::vector<uint32_t> dst(in.size());
    size_t n = meshopt_simplifySloppy(dst.data(), in.data(), in.size(), &m.positions[0].x, m.positions.size(),
                                      sizeof(glm::vec3), target, 1.0f, nullptr);
    for (size_t i = 0; i + 2 < n; i += 3) {
      out.push_back({dst[i], dst[i + 1], dst[i + 2]});
      materials.push_back(mat);
    }
  }
  m.triangles = std::move(out);
  if (has_mat) m.material_ids = std::move(materials);
}

// --triangles: the scene's meshes scaled to about `target` drawn triangles.
void scale_triangles(vct::Scene& scene, size_t target) {
  const size_t now = scene.triangle_count();
  if (now == 0 || target == 0) throw std::runtime_error("--triangles: the scene has no triangles to scale");
  if (target < now) {
    for (auto& m : scene.meshes) simplify_mesh(m, static_cast<double>(target) / now);
  } else {
    size_t count = now;
    while (count * 4 <= target) {
      for (auto& m : scene.meshes) split_triangles(m, m.triangles.size());
      count *= 4;
    }
    const double part = static_cast<double>(target - count) / (3.0 * count);  // share split once more
    if (part > 0.0)
      for (auto& m : scene.meshes) split_triangles(m, static_cast<size_t>(m.triangles.size() * part + 0.5));
  }
  for (auto& m : scene.meshes) m.revision = vct::Scene::next_revision();
}

// The frame as a numpy .npy file: float32, shape (height, width, 4).
void save_npy(const std::string& path, const std::vector<float>& rgba, int width, int height) {
  if (rgba.size() != static_cast<size_t>(width) * height * 4)
    throw std::runtime_error("--save: the last frame has no float32 image (--half 1 reads float16)");
  char dict[128];
  std::snprintf(dict, sizeof(dict), "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d, 4), }", height,
                width);
  std::string header(dict);
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header.push_back('\n');
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("--save: cannot write " + path);
  const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  const uint16_t len = static_cast<uint16_t>(header.size());
  bool ok = std::fwrite(magic, 1, 8, f) == 8 && std::fwrite(&len, 2, 1, f) == 1 &&
            std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
            std::fwrite(rgba.data(), sizeof(float), rgba.size(), f) == rgba.size();
  ok = std::fclose(f) == 0 && ok;
  if (!ok) throw std::runtime_error("--save: writing " + path + " failed");
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage =
      "usage: vct_bench SCENE.vctb [--width W] [--height H] [--frames N] [--voxels R] [--mode ldr|chdr|hdr]\n"
      "         [--bounces B] [--raster off|software|hardware] [--cones N] [--gi 0|1] [--revoxelize 0|1]\n"
      "         [--step S] [--threshold T] [--shadow none|pcf|pcss] [--shadow-size N] [--specular 0|1]\n"
      "         [--near 0|1] [--aperture RAD] [--subsample 1|2|4] [--progressive 0|1] [--light-edit 0|1] [--orbit 0|1]\n"
      "         [--lod VOXELS] [--half 0|1] [--texel-rate 0|1] [--triangles N] [--save FILE.npy]\n"
      "         [--move-lights 0|1] [--soak N]\n"
      "(what each does: the comment at the top of native/tools/vct_bench.cpp)\n";
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::fputs(usage, stdout);
    return 0;
  }
  if (argc < 2) {
    std::fputs(usage, stderr);
    return 2;
  }
  std::string path = argv[1];
  int width = 1280, height = 720, frames = 10, soak = 0;
  bool revoxelize = true, light_edit = false, orbit = false, half = false, texel_rate = false;
  bool move_lights = false;
  long long triangles = 0;
  std::string save;
  std::map<std::string, std::string> overrides;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--width")) width = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--height")) height = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--revoxelize")) revoxelize = std::atoi(argv[i + 1]) != 0;
    else if (!std::strcmp(argv[i], "--light-edit")) light_edit = std::atoi(argv[i + 1]) != 0;
    else if (!std::strcmp(argv[i], "--orbit")) orbit = std::atoi(argv[i + 1]) != 0;
    else if (!std::strcmp(argv[i], "--half")) half = std::atoi(argv[i + 1]) != 0;
    else if (!std::strcmp(argv[i], "--texel-rate")) texel_rate = std::atoi(argv[i + 1]) != 0;
    else if (!std::strcmp(argv[i], "--soak")) soak = std::atoi(argv[i + 1]) >= 1 ? std::atoi(argv[i + 1]) : -1;
    else if (!std::strcmp(argv[i], "--triangles")) triangles = std::atoll(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--save")) save = argv[i + 1];
    else if (!std::strcmp(argv[i], "--move-lights")) move_lights = std::atoi(argv[i + 1]) != 0;
    else overrides[argv[i] + 2] = argv[i + 1];
  }
  try {
    auto t0 = Clock::now();
    vct::Scene scene;
    vct::Settings settings;
    vct::load_scene(path, scene, settings);
    // The command line's settings over the snapshot's (again for each --soak load).
    auto apply = [&overrides](vct::Settings& settings) {
      for (const auto& [k, v] : overrides) {
        if (k == "voxels") settings.voxel_resolution = std::atoi(v.c_str());
        else if (k == "bounces") settings.bounces = std::atoi(v.c_str());
        else if (k == "cones") settings.diffuse_cones = std::atoi(v.c_str());
        else if (k == "gi") settings.gi = std::atoi(v.c_str()) != 0;
        else if (k == "mode")
          settings.emittance_mode = v == "hdr" ? vct::EmittanceMode::Hdr
                                    : v == "chdr" ? vct::EmittanceMode::Chdr : vct::EmittanceMode::Ldr;
        else if (k == "raster")
          settings.raster_mode = v == "off" ? vct::RasterMode::Off
                                 : v == "hardware" ? vct::RasterMode::Hardware : vct::RasterMode::Software;
        else if (k == "step") settings.step_scale = static_cast<float>(std::atof(v.c_str()));
        else if (k == "threshold") settings.opacity_threshold = static_cast<float>(std::atof(v.c_str()));
        else if (k == "shadow")
          settings.shadow_filter = v == "none" ? vct::ShadowFilter::None
                                   : v == "pcf" ? vct::ShadowFilter::Pcf : vct::ShadowFilter::Pcss;
        else if (k == "shadow-size") settings.shadow_map_size = std::atoi(v.c_str());
        else if (k == "specular") settings.indirect_specular = std::atoi(v.c_str()) != 0;
        else if (k == "near") settings.near_field_occlusion = std::atoi(v.c_str()) != 0;
        else if (k == "aperture") settings.specular_aperture_max = static_cast<float>(std::atof(v.c_str()));
        else if (k == "subsample") settings.gi_subsample = std::atoi(v.c_str());
        else if (k == "progressive") settings.progressive = std::atoi(v.c_str()) != 0;
        else if (k == "lod") settings.voxel_lod_error = static_cast<float>(std::atof(v.c_str()));
        else throw std::runtime_error("unknown option --" + k);
      }
      vct::validate(settings);
    };
    apply(settings);
    if (soak < 0) throw std::runtime_error("--soak wants a number of renders >= 1");
    if (triangles < 0) throw std::runtime_error("--triangles must be positive");
    if (triangles > 0) scale_triangles(scene, static_cast<size_t>(triangles));
    auto t1 = Clock::now();
    vct::RenderThread thread;
    std::unique_ptr<vct::Renderer> renderer;
    std::map<std::string, std::string> info;
    thread.run([&] {
      renderer = std::make_unique<vct::Renderer>();
      info = renderer->info();
    });
    auto t2 = Clock::now();
    if (light_edit)  // a light is dragged in a converged viewport: converge first (untimed)
      for (int f = 0; f < 16; ++f)
        if (thread.run([&] { return renderer->render(scene, settings, width, height); }).converged) break;
    if (soak > 0) {
      // F12 re-renders: a new Scene from the snapshot each time, one full frame.
      const bool nvx = thread.run([] { return epoxy_has_gl_extension("GL_NVX_gpu_memory_info"); });
      if (!nvx)
        std::fprintf(stderr, "vct_bench: GL_NVX_gpu_memory_info is missing: GPU memory in use is not "
                             "known, only the renderer's memory_bytes are printed\n");
      const int every = std::max(1, soak / 20), warm = std::max(1, soak / 10);
      struct Sample {
        int renders;
        long long gpu_kib, rss;
        size_t renderer;
        double frame, load;
      };
      std::vector<Sample> samples;
      std::vector<double> soak_ms;
      auto sample = [&](int renders, size_t renderer, double frame, double load) {
        Sample x{renders, thread.run([] { return gpu_used_kib(); }), rss_kib(), renderer, frame, load};
        samples.push_back(x);
        char gpu[32] = "null";
        if (x.gpu_kib >= 0) std::snprintf(gpu, sizeof gpu, "%.2f", x.gpu_kib / 1024.0);
        std::printf("{\"soak_sample\": {\"renders\": %d, \"gpu_used_mib\": %s, \"rss_mib\": %.2f, "
                    "\"renderer_mib\": %.2f, \"frame_ms\": %.1f, \"load_ms\": %.1f}}\n",
                    renders, gpu, x.rss / 1024.0, renderer / 1048576.0, frame, load);
        std::fflush(stdout);
      };
      sample(0, 0, 0.0, ms(t0, t1));
      vct::RenderResult r;
      size_t drawn = 0;
      for (int i = 1; i <= soak; ++i) {
        auto a = Clock::now();
        auto fresh = std::make_unique<vct::Scene>();  // as an F12 export: a scene of its own
        vct::Settings st;
        vct::load_scene(path, *fresh, st);
        apply(st);
        if (triangles > 0) scale_triangles(*fresh, static_cast<size_t>(triangles));
        auto b = Clock::now();
        vct::HostPool<float>::instance().give(std::move(r.rgba));  // as Python frees its array
        vct::HostPool<uint16_t>::instance().give(std::move(r.rgba_half));
        r = thread.run([&] { return renderer->render(*fresh, st, width, height, 0, half); });
        fresh.reset();
        const double f = ms(b, Clock::now());
        soak_ms.push_back(f);
        drawn = r.triangles;
        if (i % every == 0 || i == soak || i == warm || i == 1) sample(i, sum_bytes(r.memory_bytes), f, ms(a, b));
      }
      thread.run([&] { renderer.reset(); });
      if (!save.empty()) save_npy(save, r.rgba, width, height);
      auto at = [&](int renders) {
        for (const Sample& x : samples)
          if (x.renders >= renders) return x;
        return samples.back();
      };
      const Sample w = at(warm), l = samples.back();
      auto growth = [](long long a, long long b) { return a > 0 ? static_cast<double>(b) / a - 1.0 : 0.0; };
      std::sort(soak_ms.begin(), soak_ms.end());
      std::printf("{\n  \"renderer\": \"%s\",\n  \"version\": \"%s\",\n  \"device\": \"%s\",\n",
                  info["renderer"].c_str(), info["version"].c_str(), thread.context_description().c_str());
      std::printf("  \"soak\": {\"renders\": %d, \"triangles\": %zu, \"width\": %d, \"height\": %d, "
                  "\"gpu_memory_info\": %s, \"warmup_renders\": %d,\n", soak, drawn, width, height,
                  nvx ? "true" : "false", w.renders);
      if (nvx)
        std::printf("    \"gpu_used_mib\": {\"before\": %.2f, \"after_first\": %.2f, \"after_warmup\": %.2f, "
                    "\"last\": %.2f, \"max\": %.2f},\n", samples[0].gpu_kib / 1024.0, at(1).gpu_kib / 1024.0,
                    w.gpu_kib / 1024.0, l.gpu_kib / 1024.0,
                    std::max_element(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
                      return a.gpu_kib < b.gpu_kib; })->gpu_kib / 1024.0);
      else
        std::printf("    \"gpu_used_mib\": null,\n");
      std::printf("    \"rss_mib\": {\"before\": %.2f, \"after_first\": %.2f, \"after_warmup\": %.2f, "
                  "\"last\": %.2f},\n", samples[0].rss / 1024.0, at(1).rss / 1024.0, w.rss / 1024.0,
                  l.rss / 1024.0);
      std::printf("    \"renderer_mib\": {\"after_warmup\": %.2f, \"last\": %.2f},\n", w.renderer / 1048576.0,
                  l.renderer / 1048576.0);
      if (nvx) std::printf("    \"gpu_growth_after_warmup\": %.5f,\n", growth(w.gpu_kib, l.gpu_kib));
      std::printf("    \"rss_growth_after_warmup\": %.5f,\n    \"renderer_growth_after_warmup\": %.5f,\n",
                  growth(w.rss, l.rss), growth(static_cast<long long>(w.renderer), static_cast<long long>(l.renderer)));
      std::printf("    \"render_ms_median\": %.1f}\n}\n", soak_ms[soak_ms.size() / 2]);
      return 0;
    }
    std::vector<double> frame_ms, gpu_ms, readback_ms;
    vct::RenderResult first, last;
    // One frame as the loop runs them: what changes before it, then the render (camera moved ->
    // pixels in host memory when orbiting).
    auto frame = [&](int f) {
      if (revoxelize) thread.run([&] { renderer->voxels().invalidate(); });
      if (orbit)  // yaw about the camera's own vertical axis, alternating
        scene.camera.view = glm::rotate(glm::mat4(1.0f), glm::radians((f % 2) ? 0.5f : -0.5f),
                                        glm::vec3(0.0f, 1.0f, 0.0f)) * scene.camera.view;
      if (move_lights)
        for (auto& l : scene.lights) l.position.x += (f % 2) ? 1e-4f : -1e-4f;
      if (light_edit && !scene.lights.empty())
        scene.lights[0].intensity *= (f % 2) ? 0.9f : 1.0f / 0.9f;
      return thread.run([&] { return renderer->render(scene, settings, width, height, 0, half); });
    };
    for (int f = 0; f < std::max(frames, 1); ++f) {
      auto a = Clock::now();
      vct::RenderResult r = frame(f);
      frame_ms.push_back(ms(a, Clock::now()));
      double g = 0.0;
      for (const auto& [k, v] : r.timings_ms) g += v;
      gpu_ms.push_back(g);
      readback_ms.push_back(r.cpu_ms["readback"]);
      if (f == 0) first = r;
      vct::HostPool<float>::instance().give(std::move(last.rgba));  // as Python frees its array
      vct::HostPool<uint16_t>::instance().give(std::move(last.rgba_half));
      last = std::move(r);
    }
    auto medians = thread.run([&] { return renderer->median_gpu_ms(); });
    std::map<std::string, uint64_t> samples;
    vct::Renderer::TexelRate rate;
    glm::ivec3 rate_dims(0);
    int rate_levels = 0;
    if (texel_rate) {
      thread.run([&] { renderer->set_count_samples(true); });
      samples = frame(std::max(frames, 1)).samples;
      thread.run([&] { renderer->set_count_samples(false); });
      const vct::VoxelGridLayout& g = renderer->voxels().layout();
      rate_dims = glm::ivec3(6 * g.dims.x, g.dims.y, g.dims.z);
      rate_levels = std::max(g.levels, 1);
      rate = thread.run([&] { return renderer->measure_texel_rate(rate_dims, rate_levels, GL_RGBA16F); });
    }
    thread.run([&] { renderer.reset(); });
    if (!save.empty()) save_npy(save, last.rgba, width, height);
    std::vector<double> steady(frame_ms.begin() + (frame_ms.size() > 1 ? 1 : 0), frame_ms.end());
    std::sort(steady.begin(), steady.end());
    std::printf("{\n  \"renderer\": \"%s\",\n  \"version\": \"%s\",\n  \"device\": \"%s\",\n",
                info["renderer"].c_str(), info["version"].c_str(), thread.context_description().c_str());
    std::printf("  \"triangles\": %zu,\n  \"voxel_triangles\": %zu,\n  \"lights\": %zu,\n  \"width\": %d,\n  \"height\": %d,\n",
                last.triangles, last.voxel_triangles, last.lights, width, height);
    std::printf("  \"load_ms\": %.2f,\n  \"context_and_shaders_ms\": %.2f,\n", ms(t0, t1), ms(t1, t2));
    std::printf("  \"first_frame_ms\": %.2f,\n  \"first_upload_ms\": %.2f,\n", frame_ms[0],
                first.cpu_ms["upload"]);
    std::printf("  \"steady_frame_median_ms\": %.2f,\n", steady[steady.size() / 2]);
    {
      // Wall vs GPU of the same steady frames: the frame's wall time (render() call, read-back
      // into host memory included) over the sum of its passes' GPU times.
      auto median = [](std::vector<double> v, size_t from) {
        v.erase(v.begin(), v.begin() + static_cast<long>(std::min(from, v.size() - 1)));
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
      };
      const size_t skip = frame_ms.size() > 1 ? 1 : 0;
      const double wall = median(frame_ms, skip), gpu = median(gpu_ms, skip);
      std::printf("  \"readback\": \"%s\",\n  \"readback_median_ms\": %.3f,\n", half ? "float16" : "float32",
                  median(readback_ms, skip));
      std::printf("  \"gpu_frame_median_ms\": %.3f,\n  \"wall_vs_gpu\": %.3f,\n", gpu, gpu > 0.0 ? wall / gpu : 0.0);
      if (orbit) std::printf("  \"camera_to_host_ms\": %.3f,\n", wall);
      std::printf("  \"nonfinite_pixels\": %zu,\n", last.nonfinite_pixels);
    }
    if (texel_rate) {
      // Samples per second of each tracing pass: its samples (counted) over its median GPU time
      // (of the uncounted shaders). The deferred timer holds the sub-sampled gather too; the
      // bounce timer also holds the bounce's mip pass.
      std::printf("  \"samples_per_frame\": {");
      bool c = false;
      for (const auto& [k, v] : samples) {
        std::printf("%s\"%s\": %llu", c ? ", " : "", k.c_str(), static_cast<unsigned long long>(v));
        c = true;
      }
      const uint64_t deferred = samples["deferred_diffuse"] + samples["deferred_specular"] +
                                samples["gather_diffuse"] + samples["gather_specular"];
      const double d_ms = medians.count("deferred") ? medians["deferred"] : 0.0;
      const double b_ms = medians.count("voxel_bounce") ? medians["voxel_bounce"] : 0.0;
      auto per_s = [](uint64_t n, double ms) { return ms > 0.0 ? n / (ms * 1e-3) : 0.0; };
      const double d_rate = per_s(deferred, d_ms), b_rate = per_s(samples["bounce"], b_ms);
      std::printf("},\n  \"samples_per_s\": {\"deferred\": %.4g, \"voxel_bounce\": %.4g},\n", d_rate, b_rate);
      std::printf("  \"texel_rate\": {\"texture\": [%d, %d, %d], \"levels\": %d, \"format\": \"RGBA16F\", "
                  "\"samples\": %llu, \"gpu_ms\": %.3f, \"clock\": \"%s\", \"samples_per_s\": %.4g},\n",
                  rate_dims.x, rate_dims.y, rate_dims.z, rate_levels, static_cast<unsigned long long>(rate.samples),
                  rate.gpu_ms, rate.wall_clock ? "wall" : "gpu", rate.samples_per_s);
      std::printf("  \"texel_rate_ratio\": {\"deferred\": %.3f, \"voxel_bounce\": %.3f},\n",
                  rate.samples_per_s > 0 ? d_rate / rate.samples_per_s : 0.0,
                  rate.samples_per_s > 0 ? b_rate / rate.samples_per_s : 0.0);
    }
    std::printf("  \"voxel_dims\": [%d, %d, %d],\n", last.voxel_dims.x, last.voxel_dims.y, last.voxel_dims.z);
    std::printf("  \"last_frame\": {\"rasterized\": %d, \"relit\": %d, \"gathered\": %d, \"gbuffer_drawn\": %d, "
                "\"shadows_drawn\": %d},\n", last.rasterized, last.relit, last.gathered, last.gbuffer_drawn,
                last.shadows_drawn);
    std::printf("  \"gpu_median_ms\": {");
    bool comma = false;
    for (const auto& [k, v] : medians) {
      std::printf("%s\"%s\": %.3f", comma ? ", " : "", k.c_str(), v);
      comma = true;
    }
    std::printf("},\n  \"memory_bytes\": {");
    comma = false;
    for (const auto& [k, v] : last.memory_bytes) {
      std::printf("%s\"%s\": %zu", comma ? ", " : "", k.c_str(), v);
      comma = true;
    }
    std::printf("}\n}\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vct_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
