find_package(GTest REQUIRED)
include(GoogleTest)

function(intrude_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE intrude_io GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE INTRUDE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             INTRUDE_BINARY="$<TARGET_FILE:intrude>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

intrude_test(hertz_collision_test physics physics/hertz_collision_test.cpp)
intrude_test(shapes_test unit unit/shapes_test.cpp)
intrude_test(neighbor_test unit unit/neighbor_test.cpp)
intrude_test(config_test unit unit/config_test.cpp)
intrude_test(world_test unit unit/world_test.cpp)
intrude_test(liggghts_reference_test physics physics/liggghts_reference_test.cpp)
intrude_test(intrusion_test end_to_end end_to_end/intrusion_test.cpp)
add_dependencies(intrusion_test intrude)
