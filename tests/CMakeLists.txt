# GoogleTest suite: unit tests of the shared math, buckets and loader; accuracy against exact
# answers; CLI behaviour; CPU/OpenCL equivalence. tests/README.md lists what each file checks.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(tpde-tests
  test_disc_math.cpp
  test_screen_hits.cpp
  test_correction_oracle.cpp
  test_plucker.cpp
  test_cdf_search.cpp
  test_rng.cpp
  test_loader.cpp
  test_buckets.cpp
  test_accuracy.cpp
  test_equivalence.cpp
  test_cli.cpp
  test_run_eta.cpp
  test_contact_flips.cpp
  test_cli_promises.cpp
  test_cli_mapping.cpp
  test_image_content.cpp
  test_corrections.cpp
  test_moment_fit.cpp
  test_refine.cpp
  test_stability.cpp
  test_skips.cpp
  test_two_sided.cpp
  test_distant_lights.cpp
  test_glass.cpp
  test_textures.cpp
  test_hostile_input.cpp
  test_counts.cpp
  test_outputs.cpp
  test_memory.cpp
  test_stderr.cpp
  test_smoothing_bias.cpp
  test_rounds.cpp
  test_monitor.cpp
  test_scale.cpp
  test_pilot_reps.cpp
  test_vertex_radius.cpp
  test_exposure_camera.cpp
  test_formats_out.cpp
  test_gltf_scene.cpp
  test_gltf_hostile.cpp
  test_render_command.cpp
  test_result_hostile.cpp
  test_reference.cpp
  test_direct_light.cpp
  test_contacts.cpp
  test_leaks.cpp
  test_real_scenes.cpp
  test_defaults.cpp
  test_isa_clones.cpp
  test_option_table.cpp
  test_light_groups.cpp
  test_directional.cpp)
# stb: tests write PNG/JPEG textures; tinygltf and OpenEXR: tests read the outputs back.
# tpde_cli: test_defaults.cpp reads tpde-cl's defaults through its flag parser.
target_link_libraries(tpde-tests PRIVATE tpde_testkit tpde_cli GTest::gtest_main ${STB_LIBRARY} TinyGLTF::TinyGLTF
                                         OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
target_compile_definitions(tpde-tests PRIVATE
  TPDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TPDE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  TPDE_CLI="$<TARGET_FILE:tpde-cl>"
  TPDE_SCENE_TOOL="$<TARGET_FILE:tpde-scene>")
add_dependencies(tpde-tests tpde-cl tpde-scene)
# tpde-cl under mpirun (test_mpi.cpp), where it was built with MPI and mpirun is there.
if(TPDE_MPI AND MPIEXEC_EXECUTABLE)
  target_sources(tpde-tests PRIVATE test_mpi.cpp)
  target_compile_definitions(tpde-tests PRIVATE TPDE_MPIRUN="${MPIEXEC_EXECUTABLE}")
endif()
gtest_discover_tests(tpde-tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
  PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")

# The install works and a consumer builds against it with find_package(tpde).
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}/tests/consumer
          -DGEN=${CMAKE_GENERATOR} -P ${PROJECT_SOURCE_DIR}/tests/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)
