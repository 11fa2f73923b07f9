add_executable(intrude main.cpp run_command.cpp simulate_command.cpp sweep_command.cpp)
target_link_libraries(intrude PRIVATE intrude_sweep CLI11::CLI11)
