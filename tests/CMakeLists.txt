find_package(GTest REQUIRED)
include(GoogleTest)

function(intrude_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE intrude_io GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE INTRUDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             INTRUDE_BINARY="$<TARGET_FILE:intrude>")
  # Passive OpenMP waits: ctest -j runs tests side by side, and spinning threads of one test
  # would otherwise starve another that asked for two threads (100x slower, measured).
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
                       ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endfunction()

intrude_test(hertz_collision_test physics physics/hertz_collision_test.cpp)
intrude_test(contact_law_test physics physics/contact_law_test.cpp)
intrude_test(shapes_test unit unit/shapes_test.cpp)
intrude_test(mesh_test unit unit/mesh_test.cpp)
intrude_test(neighbor_test unit unit/neighbor_test.cpp)
intrude_test(periodic_test unit unit/periodic_test.cpp)
intrude_test(replicate_test unit unit/replicate_test.cpp)
intrude_test(config_test unit unit/config_test.cpp)
intrude_test(world_test unit unit/world_test.cpp)
intrude_test(block_schedule_test unit unit/block_schedule_test.cpp)
intrude_test(hertz_batch_test unit unit/hertz_batch_test.cpp)
intrude_test(batch_gather_test unit unit/batch_gather_test.cpp)
intrude_test(liggghts_reference_test physics physics/liggghts_reference_test.cpp)
intrude_test(intrusion_test end_to_end end_to_end/intrusion_test.cpp)
add_dependencies(intrusion_test intrude)
intrude_test(sweep_test unit unit/sweep_test.cpp)
target_link_libraries(sweep_test PRIVATE intrude_sweep)
intrude_test(sweep_results_test unit unit/sweep_results_test.cpp)
target_link_libraries(sweep_results_test PRIVATE intrude_sweep)
intrude_test(run_files_test unit unit/run_files_test.cpp)
target_link_libraries(run_files_test PRIVATE intrude_run)
intrude_test(sweep_resume_test end_to_end end_to_end/sweep_resume_test.cpp)
add_dependencies(sweep_resume_test intrude)
intrude_test(run_resume_test end_to_end end_to_end/run_resume_test.cpp)
add_dependencies(run_resume_test intrude)
intrude_test(analysis_test unit unit/analysis_test.cpp)
target_link_libraries(analysis_test PRIVATE intrude_analysis)
intrude_test(vtk_test unit unit/vtk_test.cpp)
intrude_test(rod_contact_test physics physics/rod_contact_test.cpp)
intrude_test(mesh_contact_test physics physics/mesh_contact_test.cpp)
intrude_test(deposit_test unit unit/deposit_test.cpp)
intrude_test(deposit_bed_test end_to_end end_to_end/deposit_bed_test.cpp)

# Every #include between modules is a declared CMake dependency (and the check finds a missing one).
add_test(NAME module_deps COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/tools/check_module_deps.py
         ${CMAKE_SOURCE_DIR})
add_test(NAME module_deps_check_test
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/tools/check_module_deps_test.py)
set_tests_properties(module_deps module_deps_check_test PROPERTIES LABELS unit)
