# tpde-cl: radiosity by density estimation on the tangent plane, with OpenCL-accelerated estimation.
cmake_minimum_required(VERSION 3.22)
project(tpde-cl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TPDE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TPDE_FUZZ "Build the libFuzzer harness (clang; instruments the library)" OFF)
option(TPDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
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

# The shared math must round the same way on the host as in the kernels: no fused multiply-adds.
add_compile_options(-Wall -Wextra -ffp-contract=off)

# kernels/*.cl (with the shared headers they include) become one C++ source of string literals.
set(TPDE_KERNEL_HEADERS ${CMAKE_SOURCE_DIR}/kernels/disc_math.h ${CMAKE_SOURCE_DIR}/kernels/estimate_vertex.h)
set(TPDE_KERNEL_PROGRAMS ${CMAKE_SOURCE_DIR}/kernels/estimate.cl)
string(REPLACE ";" "|" TPDE_KERNEL_HEADERS_ARG "${TPDE_KERNEL_HEADERS}")
string(REPLACE ";" "|" TPDE_KERNEL_PROGRAMS_ARG "${TPDE_KERNEL_PROGRAMS}")
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/embedded_kernels.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_BINARY_DIR}/embedded_kernels.cpp
          "-DHEADERS=${TPDE_KERNEL_HEADERS_ARG}" "-DPROGRAMS=${TPDE_KERNEL_PROGRAMS_ARG}" -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${TPDE_KERNEL_HEADERS} ${TPDE_KERNEL_PROGRAMS} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)

add_library(tpde STATIC
  host/obj_loader.cpp
  host/scene.cpp
  host/sample_mesh.cpp
  host/refine.cpp
  host/scene_gen.cpp
  host/tracer.cpp
  host/buckets.cpp
  host/disc_clip.cpp
  host/estimator_cpu.cpp
  host/estimator_cl.cpp
  host/pipeline.cpp
  host/photon_map.cpp
  host/ply_writer.cpp
  host/atomic_file.cpp
  host/tonemap.cpp
  host/progress.cpp
  host/render.cpp
  ${CMAKE_BINARY_DIR}/embedded_kernels.cpp)
target_include_directories(tpde PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/host> $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/kernels>
  $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/tpde>)
target_compile_definitions(tpde PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
  CL_HPP_ENABLE_EXCEPTIONS)
target_link_libraries(tpde PUBLIC embree TBB::tbb tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json
  PNG::PNG OpenCL::OpenCL nanoflann::nanoflann)

add_executable(tpde-cl host/main.cpp)
target_link_libraries(tpde-cl PRIVATE tpde CLI11::CLI11)

add_executable(tpde-scene host/scene_gen_main.cpp)
target_link_libraries(tpde-scene PRIVATE tpde CLI11::CLI11)

if(TPDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TPDE_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installation: the tool, the library, its headers and a CMake package (find_package(tpde)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS tpde tpde-cl tpde-scene EXPORT tpdeTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB TPDE_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.h ${CMAKE_SOURCE_DIR}/kernels/*.h)
install(FILES ${TPDE_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tpde)
install(EXPORT tpdeTargets NAMESPACE tpde:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)
configure_package_config_file(cmake/tpdeConfig.cmake.in ${CMAKE_BINARY_DIR}/tpdeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/tpdeConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/tpdeConfig.cmake ${CMAKE_BINARY_DIR}/tpdeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tpde)

# Benchmarks (bench/): built, never run as tests.
add_executable(tpde-bench-estimate bench/estimate_bench.cpp)
target_link_libraries(tpde-bench-estimate PRIVATE tpde CLI11::CLI11)
add_executable(tpde-bench-accuracy bench/accuracy_bench.cpp)
target_link_libraries(tpde-bench-accuracy PRIVATE tpde CLI11::CLI11)
add_executable(tpde-bench-sweep bench/sweep_bench.cpp)
target_link_libraries(tpde-bench-sweep PRIVATE tpde CLI11::CLI11)
add_executable(tpde-bench-trace bench/trace_bench.cpp)
target_link_libraries(tpde-bench-trace PRIVATE tpde CLI11::CLI11)
add_executable(tpde-bench-buckets bench/buckets_bench.cpp)
target_link_libraries(tpde-bench-buckets PRIVATE tpde CLI11::CLI11)
