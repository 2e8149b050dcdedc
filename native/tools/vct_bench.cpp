// vct_bench SCENE.vctb [--width W] [--height H] [--frames N] [--voxels R] [--mode ldr|chdr|hdr]
//           [--bounces B] [--raster off|software|hardware] [--cones N] [--gi 0|1] [--revoxelize 0|1]
//           [--step S] [--threshold T] [--shadow none|pcf|pcss] [--shadow-size N] [--specular 0|1]
//           [--aperture RAD] [--subsample 1|2|4] [--progressive 0|1] [--light-edit 0|1] [--orbit 0|1]
//           [--lod VOXELS] [--half 0|1] [--texel-rate 0|1]
// --light-edit 1 changes the first light's power before every frame (progressive: re-injection).
// --orbit 1 turns the camera by 0.5 deg before every frame (G-buffer and gather redrawn): each
//   frame's wall time is then camera moved -> pixels in host memory ("camera_to_host_ms").
// --half 1 reads the image back as float16 (the viewport's read-back).
// --texel-rate 1 then renders one more frame (the same work as the timed ones) with the
//   VCT_COUNT_SAMPLES shaders to count the 3D samples per pass, and measures the GPU's sustained
//   trilinear-mip 3D sample rate on a texture of the grid's size and format (docs/performance.md).
// Every run prints the wall vs GPU time of the steady frames ("wall_vs_gpu").
// Replays a scene exported from Blender (docs/performance.md): times the context creation, the
// upload and N frames, prints JSON. Runs where Blender is not installed (the GPU server).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "host_pool.h"
#include "render_thread.h"
#include "renderer.h"
#include "scene_io.h"

using Clock = std::chrono::steady_clock;
static double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: vct_bench SCENE.vctb [--width W] [--height H] [--frames N]\n");
    return 2;
  }
  std::string path = argv[1];
  int width = 1280, height = 720, frames = 10;
  bool revoxelize = true, light_edit = false, orbit = false, half = false, texel_rate = false;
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
    else overrides[argv[i] + 2] = argv[i + 1];
  }
  try {
    auto t0 = Clock::now();
    vct::Scene scene;
    vct::Settings settings;
    vct::load_scene(path, scene, settings);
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
      else if (k == "aperture") settings.specular_aperture_max = static_cast<float>(std::atof(v.c_str()));
      else if (k == "subsample") settings.gi_subsample = std::atoi(v.c_str());
      else if (k == "progressive") settings.progressive = std::atoi(v.c_str()) != 0;
      else if (k == "lod") settings.voxel_lod_error = static_cast<float>(std::atof(v.c_str()));
      else throw std::runtime_error("unknown option --" + k);
    }
    vct::validate(settings);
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
    std::vector<double> frame_ms, gpu_ms, readback_ms;
    vct::RenderResult first, last;
    // One frame as the loop runs them: what changes before it, then the render (camera moved ->
    // pixels in host memory when orbiting).
    auto frame = [&](int f) {
      if (revoxelize) thread.run([&] { renderer->voxels().invalidate(); });
      if (orbit)  // yaw about the camera's own vertical axis, alternating
        scene.camera.view = glm::rotate(glm::mat4(1.0f), glm::radians((f % 2) ? 0.5f : -0.5f),
                                        glm::vec3(0.0f, 1.0f, 0.0f)) * scene.camera.view;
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
