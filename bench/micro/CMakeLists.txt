add_executable(intrude_micro micro_bench.cpp mesh_bench.cpp)
target_link_libraries(intrude_micro PRIVATE intrude_io benchmark::benchmark)
