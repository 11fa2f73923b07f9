add_executable(intrude_scaling scaling.cpp)
target_link_libraries(intrude_scaling PRIVATE intrude_run CLI11::CLI11)
