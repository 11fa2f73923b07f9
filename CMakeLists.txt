cmake_minimum_required(VERSION 3.22)
project(intrude VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# sqrt without the errno branch (identical results); no fused multiply-adds, so that results do
# not depend on the compiler's default or the CPU (contraction would change the last bits).
add_compile_options(-fno-math-errno -ffp-contract=off)

option(INTRUDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(INTRUDE_BUILD_TESTS "Build the tests" ON)
option(INTRUDE_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(assimp REQUIRED)  # mesh files (STL, OBJ) of boundary/mesh.cpp

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(INTRUDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(src/intrude/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/intrude/core/version.hpp)

# One library per module; dependencies point one way:
# core <- contact, neighbor <- boundary <- sim <- analysis, scene <- io <- run, sweep <- apps
# Every #include "intrude/<module>/..." between modules must be a declared dependency
# (tests/tools/check_module_deps.py, run by CTest).
function(intrude_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(intrude_${name} STATIC ${M_SOURCES})
  target_include_directories(intrude_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(intrude_${name} PUBLIC ${M_DEPS})
endfunction()

intrude_module(core SOURCES src/intrude/core/particles.cpp src/intrude/core/material.cpp
               src/intrude/core/atomic_file.cpp
               DEPS OpenMP::OpenMP_CXX ZLIB::ZLIB)
intrude_module(neighbor SOURCES src/intrude/neighbor/cell_grid.cpp src/intrude/neighbor/counting_sort.cpp src/intrude/neighbor/pair_list.cpp
               src/intrude/neighbor/periodic_images.cpp
               DEPS intrude_core)
intrude_module(contact SOURCES src/intrude/contact/hertz_batch.cpp src/intrude/contact/batch_gather.cpp
               DEPS intrude_core)
# The SIMD force law: with trapping math GCC 12 vectorises its selects only with AVX-512's masked
# operations ("control flow in loop": a multiplication it sank into one side of a select could
# trap); without it the AVX2 and SSE2 clones vectorise too. Trapping math only keeps operations
# that might raise a floating-point exception from being executed speculatively; it changes no
# value (HertzBatch.MatchesScalarKernelBitForBit).
set_source_files_properties(src/intrude/contact/hertz_batch.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
intrude_module(boundary SOURCES src/intrude/boundary/body.cpp src/intrude/boundary/tessellate.cpp
               src/intrude/boundary/motion.cpp src/intrude/boundary/mesh.cpp
               DEPS intrude_core)
target_link_libraries(intrude_boundary PRIVATE assimp::assimp)
intrude_module(sim SOURCES src/intrude/sim/world.cpp src/intrude/sim/block_schedule.cpp src/intrude/sim/thread_governor.cpp
               src/intrude/sim/integrate_stage.cpp src/intrude/sim/neighbor_stage.cpp
               src/intrude/sim/pair_stage.cpp src/intrude/sim/boundary_stage.cpp
               src/intrude/sim/checkpoint.cpp
               DEPS intrude_neighbor intrude_boundary intrude_contact)
intrude_module(scene SOURCES src/intrude/scene/bed.cpp src/intrude/scene/deposit.cpp src/intrude/scene/intrusion.cpp
               src/intrude/scene/measure.cpp src/intrude/scene/bodies.cpp src/intrude/scene/runaway.cpp
               DEPS intrude_sim fmt::fmt)
intrude_module(rft SOURCES src/intrude/rft/rft.cpp src/intrude/rft/predict.cpp
               DEPS intrude_scene fmt::fmt)
intrude_module(analysis SOURCES src/intrude/analysis/snapshot.cpp src/intrude/analysis/fields.cpp
               DEPS intrude_sim)
intrude_module(io SOURCES src/intrude/io/config.cpp src/intrude/io/config_schema.cpp src/intrude/io/body_spec.cpp
               src/intrude/io/scene_file.cpp
               src/intrude/io/files.cpp src/intrude/io/progress.cpp
               src/intrude/io/toml_reader.cpp src/intrude/io/vtk.cpp
               DEPS intrude_scene intrude_analysis tomlplusplus::tomlplusplus fmt::fmt
               nlohmann_json::nlohmann_json ZLIB::ZLIB)
intrude_module(run SOURCES src/intrude/run/checkpoint.cpp src/intrude/run/outputs.cpp
               DEPS intrude_io)

intrude_module(sweep SOURCES src/intrude/sweep/sweep.cpp src/intrude/sweep/results.cpp
               DEPS intrude_io)

add_subdirectory(apps/intrude)
add_subdirectory(tools)

if(INTRUDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(INTRUDE_BUILD_BENCH)
  add_subdirectory(bench/scaling)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench/micro)
  endif()
endif()
