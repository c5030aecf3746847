# libFuzzer build (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DTPDE_FUZZ=ON
# scripts/fuzz.sh does that and runs it for a bounded time on fuzz/corpus.
add_executable(fuzz-scene fuzz_scene.cpp)
target_link_libraries(fuzz-scene PRIVATE tpde_internal)
target_compile_options(fuzz-scene PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz-scene PRIVATE -fsanitize=fuzzer,address,undefined)
