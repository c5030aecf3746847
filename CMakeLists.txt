# tpde-cl: radiosity by density estimation on the tangent plane, with OpenCL-accelerated estimation.
# Targets: tpde (the library, public headers in include/tpde), tpde_testkit (scene generators with
# exact answers, the Lambert formula and the brute-force oracle), the apps tpde-cl and tpde-scene,
# the tests (TPDE_BUILD_TESTS) and the benchmarks (TPDE_BUILD_BENCH).
cmake_minimum_required(VERSION 3.22)
project(tpde-cl VERSION 0.2.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TPDE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TPDE_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(TPDE_WERROR "Treat warnings as errors (CI)" OFF)
option(TPDE_FUZZ "Build the libFuzzer harness (clang; instruments the library)" OFF)
option(TPDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
include(CMakeDependentOption)
# Not in the sanitizer and fuzzer builds: an instrumented module cannot load into python3.
cmake_dependent_option(TPDE_PYTHON "Build the Python module (python/: pybind11-dev, python3-dev)" ON
                       "NOT TPDE_FUZZ;NOT TPDE_SANITIZE" OFF)
if(TPDE_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static library goes into the module
endif()
if(TPDE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(TPDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(nanoflann REQUIRED)
find_package(OpenCL REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: a shared library with stb and nlohmann json inside
find_package(OpenEXR 3 REQUIRED)
# stb_image (Debian's libstb-dev ships no CMake or usable pkg-config target: found by path).
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
# MPI is optional: with it, tpde-cl runs under mpirun as ranks that share one solve
# (host/apps/mpi_ranks.cpp); without it, or run without mpirun, it is one process as ever.
find_package(MPI COMPONENTS CXX QUIET)
include(CMakeDependentOption)
cmake_dependent_option(TPDE_MPI "Build tpde-cl with MPI (mpirun -np K tpde-cl ...)" ON "MPI_CXX_FOUND" OFF)
# CI sets this so that the MPI tests fail the build where MPI is missing instead of vanishing.
option(TPDE_REQUIRE_MPI "Stop the configure where MPI or mpirun is missing" OFF)
if(TPDE_REQUIRE_MPI AND NOT (TPDE_MPI AND MPIEXEC_EXECUTABLE))
  message(FATAL_ERROR "TPDE_REQUIRE_MPI is set but MPI (libopenmpi-dev, openmpi-bin) or mpirun was not found")
endif()

# Warnings for every target of the project (opt-in -Werror for CI). GCC 12's -Wrestrict reports
# std::string concatenations that cannot overlap (GCC bug 105329), so it is left out there.
add_library(tpde_warnings INTERFACE)
target_compile_options(tpde_warnings INTERFACE -Wall -Wextra $<$<BOOL:${TPDE_WERROR}>:-Werror>
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

# The shared estimator math (kernels/*.h) compiled as C++: it must round as the kernels do, so no
# fused multiply-adds in any target that compiles it.
add_library(tpde_devmath INTERFACE)
target_include_directories(tpde_devmath INTERFACE ${PROJECT_SOURCE_DIR}/kernels)
# -Wno-psabi: GCC notes that 32-byte vector arguments pass differently with and without AVX; the
# shared vector helpers are inline and never cross a compiled interface.
target_compile_options(tpde_devmath INTERFACE -ffp-contract=off $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)

configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/tpde/version.h @ONLY)

# kernels/*.cl (with the shared headers they include) become one C++ source of string literals.
set(TPDE_KERNEL_HEADERS ${PROJECT_SOURCE_DIR}/kernels/tp_platform.h ${PROJECT_SOURCE_DIR}/kernels/disc_math.h
                        ${PROJECT_SOURCE_DIR}/kernels/estimate_vertex.h)
set(TPDE_KERNEL_PROGRAMS ${PROJECT_SOURCE_DIR}/kernels/estimate.cl)
string(REPLACE ";" "|" TPDE_KERNEL_HEADERS_ARG "${TPDE_KERNEL_HEADERS}")
string(REPLACE ";" "|" TPDE_KERNEL_PROGRAMS_ARG "${TPDE_KERNEL_PROGRAMS}")
add_custom_command(
  OUTPUT ${PROJECT_BINARY_DIR}/embedded_kernels.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${PROJECT_BINARY_DIR}/embedded_kernels.cpp -DROOT=${PROJECT_SOURCE_DIR}
          "-DHEADERS=${TPDE_KERNEL_HEADERS_ARG}" "-DPROGRAMS=${TPDE_KERNEL_PROGRAMS_ARG}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${TPDE_KERNEL_HEADERS} ${TPDE_KERNEL_PROGRAMS} ${PROJECT_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)

# The CPU estimator's per-tile loop, compiled for the baseline and for AVX2 (chosen at run time).
foreach(isa baseline avx2)
  add_library(tpde_cpu_tiles_${isa} OBJECT host/estimate/cpu_tiles.cpp)
  target_compile_definitions(tpde_cpu_tiles_${isa} PRIVATE TPDE_TILE_FN=estimate_tile_${isa})
  target_include_directories(tpde_cpu_tiles_${isa} PRIVATE ${PROJECT_SOURCE_DIR}/host ${PROJECT_SOURCE_DIR}/include
                                                            ${PROJECT_BINARY_DIR}/include)
  target_link_libraries(tpde_cpu_tiles_${isa} PRIVATE tpde_warnings tpde_devmath)
  # No errno from sqrt, so that it compiles to one instruction.
  target_compile_options(tpde_cpu_tiles_${isa} PRIVATE -fno-math-errno)
  target_compile_features(tpde_cpu_tiles_${isa} PRIVATE cxx_std_20)
endforeach()
target_compile_options(tpde_cpu_tiles_avx2 PRIVATE -mavx2)

# The library, by stage: scene/ (loading, sample mesh), trace/ (Embree photon paths), estimate/
# (buckets, disc clips, the CPU and OpenCL back ends, the photon map), solve/ (options and the
# passes), output/ (PLY, renders, atomic files).
add_library(tpde STATIC
  host/common/progress.cpp
  host/common/run_eta.cpp
  host/common/process_memory.cpp
  host/common/isa_clones.cpp
  host/scene/input_error.cpp
  host/scene/text_file.cpp
  host/scene/obj_parser.cpp
  host/scene/mtl_reader.cpp
  host/scene/obj_loader.cpp
  host/scene/gltf_loader.cpp
  host/scene/gltf_validate.cpp
  host/scene/array_scene.cpp
  host/scene/scene.cpp
  host/scene/texture.cpp
  host/scene/texture_mips.cpp
  host/scene/texture_gather.cpp
  host/scene/sample_mesh.cpp
  host/scene/refine.cpp
  host/scene/adaptive_refine.cpp
  host/scene/contact_corners.cpp
  host/scene/contact_split.cpp
  host/scene/contact_flips.cpp
  host/trace/emitters.cpp
  host/trace/light_groups.cpp
  host/trace/tracer.cpp
  host/trace/embree_scene.cpp
  host/trace/direct_light.cpp
  host/trace/surface_start.cpp
  host/reference/path_tracer.cpp
  host/reference/surface_points.cpp
  host/estimate/frames.cpp
  host/estimate/buckets.cpp
  host/estimate/tiles.cpp
  host/estimate/disc_clip.cpp
  host/estimate/moment_fit.cpp
  host/estimate/estimator_cpu.cpp
  host/estimate/cl_devices.cpp
  host/estimate/estimator_cl.cpp
  host/estimate/disc_estimator.cpp
  host/estimate/photon_map.cpp
  host/solve/options.cpp
  host/solve/option_ranges.cpp
  host/solve/memory_plan.cpp
  host/solve/stats.cpp
  host/solve/error_summary.cpp
  host/solve/rank_split.cpp
  host/solve/replicate_error.cpp
  host/solve/directional.cpp
  host/solve/smoothing_bias.cpp
  host/solve/pilot_reps.cpp
  host/solve/vertex_radius.cpp
  host/solve/vertex_rings.cpp
  host/solve/rounds.cpp
  host/solve/refinement.cpp
  host/solve/back_sides.cpp
  host/solve/solve.cpp
  host/output/atomic_file.cpp
  host/output/tonemap.cpp
  host/output/ply_writer.cpp
  host/output/ply_reader.cpp
  host/output/result_reader.cpp
  host/output/gltf_writer.cpp
  host/output/exr_writer.cpp
  host/output/camera.cpp
  host/output/relight.cpp
  host/output/render.cpp
  $<TARGET_OBJECTS:tpde_cpu_tiles_baseline> $<TARGET_OBJECTS:tpde_cpu_tiles_avx2>
  ${PROJECT_BINARY_DIR}/embedded_kernels.cpp)
add_library(tpde::tpde ALIAS tpde)
target_compile_features(tpde PUBLIC cxx_std_20)
set_target_properties(tpde PROPERTIES CXX_EXTENSIONS OFF)
target_include_directories(tpde
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:include>
  PRIVATE ${PROJECT_SOURCE_DIR}/host ${STB_INCLUDE_DIR})
target_compile_definitions(tpde PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
  CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(tpde
  PRIVATE $<BUILD_INTERFACE:tpde_warnings> $<BUILD_INTERFACE:tpde_devmath>
          embree TBB::tbb tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json PNG::PNG OpenCL::OpenCL
          nanoflann::nanoflann TinyGLTF::TinyGLTF OpenEXR::OpenEXR ${STB_LIBRARY})

# The library's internal headers, for the project's own apps, tests and benchmarks.
add_library(tpde_internal INTERFACE)
target_include_directories(tpde_internal INTERFACE ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(tpde_internal INTERFACE tpde tpde_devmath tpde_warnings embree TBB::tbb)

# Scenes with exact answers, Lambert's formula and the brute-force oracle (tests, benches, tpde-scene).
add_library(tpde_testkit STATIC host/testkit/scene_gen.cpp)
target_link_libraries(tpde_testkit PUBLIC tpde_internal)

# The command line's flags: tpde-cl's, and the Python module's solve settings.
add_library(tpde_cli STATIC host/apps/cli_options.cpp host/apps/help_formatter.cpp host/apps/option_table.cpp
            host/apps/solve_flags.cpp host/apps/value_parsers.cpp)
target_link_libraries(tpde_cli PUBLIC tpde_internal CLI11::CLI11)

add_executable(tpde-cl host/apps/tpde_cl.cpp host/apps/output_paths.cpp host/apps/mpi_ranks.cpp)
target_link_libraries(tpde-cl PRIVATE tpde_cli)
if(TPDE_MPI)
  target_compile_definitions(tpde-cl PRIVATE TPDE_WITH_MPI=1)
  target_link_libraries(tpde-cl PRIVATE MPI::MPI_CXX)
endif()

add_executable(tpde-scene host/apps/tpde_scene.cpp)
target_link_libraries(tpde-scene PRIVATE tpde_testkit CLI11::CLI11)

if(TPDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TPDE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TPDE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TPDE_PYTHON)
  add_subdirectory(python)
endif()

# Installation: the tools, the library, its public headers and a CMake package (find_package(tpde)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(TPDE_PUBLIC_HEADERS
  include/tpde/tpde.h include/tpde/types.h include/tpde/scene.h include/tpde/load.h
  include/tpde/sample_mesh.h include/tpde/options.h include/tpde/solution.h include/tpde/output.h
  include/tpde/devices.h include/tpde/ranks.h include/tpde/relight.h include/tpde/monitor.h ${PROJECT_BINARY_DIR}/include/tpde/version.h)
install(TARGETS tpde tpde-cl tpde-scene EXPORT tpdeTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${TPDE_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tpde)
install(EXPORT tpdeTargets NAMESPACE tpde:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)
configure_package_config_file(cmake/tpdeConfig.cmake.in ${PROJECT_BINARY_DIR}/tpdeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tpdeConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tpdeConfig.cmake ${PROJECT_BINARY_DIR}/tpdeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)
