# Benchmarks (bench/*.sh run them): built with -DTPDE_BUILD_BENCH=ON, never run as tests.
foreach(b estimate accuracy sweep trace buckets crease splat)
  add_executable(tpde-bench-${b} ${b}_bench.cpp)
  set_target_properties(tpde-bench-${b} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_link_libraries(tpde-bench-${b} PRIVATE tpde_testkit CLI11::CLI11)
endforeach()
target_link_libraries(tpde-bench-crease PRIVATE embree TBB::tbb)
target_link_libraries(tpde-bench-splat PRIVATE embree TBB::tbb)
# The real-scene table (bench/real_accuracy.sh): it reads tpde-cl's own scene and light flags.
add_executable(tpde-bench-real real_accuracy_bench.cpp)
set_target_properties(tpde-bench-real PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(tpde-bench-real PRIVATE tpde_cli)
