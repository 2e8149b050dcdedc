cmake_minimum_required(VERSION 3.20)
project(vct LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VCT_BUILD_TESTS "Build the GoogleTest unit tests" ON)

# Blender 3.4 from Debian runs the system Python 3.11: build the module for exactly that interpreter.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_package(Threads REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)  # Debian: libmeshoptimizer-dev

# Shaders are embedded into the library (so the installed add-on needs no shader path);
# VCT_SHADER_DIR at run time loads them from disk instead, for shader development.
file(GLOB VCT_SHADER_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*)
set(VCT_EMBEDDED_SHADERS ${CMAKE_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${VCT_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${VCT_EMBEDDED_SHADERS} -DSHADER_DIR=${CMAKE_SOURCE_DIR}/shaders
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${VCT_SHADER_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders")

# Sanitizers (scripts/sanitize-and-fuzz.sh, in CI): AddressSanitizer + UndefinedBehaviorSanitizer
# on every target of this build tree.
option(VCT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(VCT_FUZZ "Build the libFuzzer target for the snapshot loader (clang)" OFF)
if(VCT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(vct_core STATIC
  native/src/egl_context.cpp
  native/src/render_thread.cpp
  native/src/shader_library.cpp
  native/src/compute_programs.cpp
  native/src/gl_resources.cpp
  native/src/gpu_timer.cpp
  native/src/scene.cpp
  native/src/scene_io.cpp
  native/src/gpu_scene.cpp
  native/src/renderer.cpp
  native/src/shadow_pass.cpp
  native/src/geometry_pass.cpp
  native/src/deferred_pass.cpp
  native/src/voxel_grid.cpp
  native/src/voxel_gi.cpp
  native/src/voxel_grids.cpp
  native/src/voxel_inspect.cpp
  native/src/voxel_stages.cpp
  native/src/hud_pass.cpp
  native/src/environment.cpp
  ${VCT_EMBEDDED_SHADERS})
target_include_directories(vct_core PUBLIC native/src shaders)
target_compile_definitions(vct_core PUBLIC GLM_FORCE_XYZW_ONLY VCT_SOURCE_SHADER_DIR="${CMAKE_SOURCE_DIR}/shaders")
target_link_libraries(vct_core PUBLIC glm::glm PkgConfig::EPOXY PkgConfig::EGL Threads::Threads
                      meshoptimizer::meshoptimizer)
target_compile_options(vct_core PRIVATE -Wall -Wextra)

# Dear ImGui (Debian: libimgui-dev, a static PIC library) draws the profiler HUD; without it the
# HUD draws nothing and the renderer says so in its warnings.
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(IMGUI_LIBRARY NAMES imgui)
find_library(STB_LIBRARY NAMES libstb.a stb)  # ImGui's font rasterizer (stb_truetype)
if(IMGUI_INCLUDE_DIR AND IMGUI_LIBRARY AND STB_LIBRARY)
  target_include_directories(vct_core PRIVATE ${IMGUI_INCLUDE_DIR})
  target_compile_definitions(vct_core PRIVATE VCT_HAVE_IMGUI)
  target_link_libraries(vct_core PRIVATE ${IMGUI_LIBRARY} ${STB_LIBRARY})
else()
  message(WARNING "Dear ImGui not found (apt install libimgui-dev): the profiler HUD is disabled")
endif()

pybind11_add_module(vct_native native/python/module.cpp)
target_link_libraries(vct_native PRIVATE vct_core)
set_target_properties(vct_native PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

add_executable(vct_bench native/tools/vct_bench.cpp)
target_link_libraries(vct_bench PRIVATE vct_core)

# The snapshot loader's libFuzzer target (clang only; scripts/sanitize-and-fuzz.sh, in CI).
if(VCT_FUZZ)
  add_executable(vct_fuzz_scene_io native/tools/fuzz_scene_io.cpp native/src/scene.cpp native/src/scene_io.cpp)
  target_include_directories(vct_fuzz_scene_io PRIVATE native/src shaders)
  target_compile_definitions(vct_fuzz_scene_io PRIVATE GLM_FORCE_XYZW_ONLY)
  target_link_libraries(vct_fuzz_scene_io PRIVATE glm::glm)
  target_compile_options(vct_fuzz_scene_io PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(vct_fuzz_scene_io PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

if(VCT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_executable(vct_unit_tests tests/native/test_math.cpp tests/native/test_scene.cpp
                 tests/native/test_shader_library.cpp)
  target_link_libraries(vct_unit_tests PRIVATE vct_core GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(vct_unit_tests)
endif()

# The add-on zip for Preferences -> Add-ons: addon/ as package "vct" with the native module inside.
add_custom_target(addon_zip
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DBIN=${CMAKE_BINARY_DIR}
          -DMODULE=$<TARGET_FILE:vct_native> -P ${CMAKE_SOURCE_DIR}/cmake/addon_zip.cmake
  DEPENDS vct_native
  COMMENT "Packing build/vct-addon.zip")

# The Blender 4.2+ extension (Preferences -> Get Extensions -> Install from Disk, or
# `blender --command extension install-file`): the add-on, extension/blender_manifest.toml and
# vct_native as a wheel in wheels/.
add_custom_target(extension_zip
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/cmake/extension_zip.py ${CMAKE_SOURCE_DIR}
          $<TARGET_FILE:vct_native> ${CMAKE_BINARY_DIR}/vct-extension.zip
  DEPENDS vct_native
  COMMENT "Packing build/vct-extension.zip")
