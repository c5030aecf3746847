# libFuzzer build (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DTPDE_FUZZ=ON
# scripts/fuzz.sh does that and runs it for a bounded time on fuzz/corpus. The harness includes
# tpde-cl's option parsing and output path checks, so command lines are fuzzed as the CLI reads them.
add_executable(fuzz-scene fuzz_scene.cpp ${PROJECT_SOURCE_DIR}/host/apps/output_paths.cpp)
target_link_libraries(fuzz-scene PRIVATE tpde_cli)
target_compile_options(fuzz-scene PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz-scene PRIVATE -fsanitize=fuzzer,address,undefined)

# The result readers (`tpde-cl render`: PLY, .gltf, .glb) and the glTF scene loader, each alone.
foreach(target result gltf)
  add_executable(fuzz-${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz-${target} PRIVATE tpde_internal)
  target_compile_options(fuzz-${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz-${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
