add_executable(intrude main.cpp run_command.cpp simulate_command.cpp)
target_link_libraries(intrude PRIVATE intrude_io CLI11::CLI11)
