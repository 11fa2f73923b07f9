add_executable(intrude main.cpp run_command.cpp simulate_command.cpp sweep_command.cpp case_pool.cpp
               analyze_command.cpp rft_command.cpp)
target_link_libraries(intrude PRIVATE intrude_run intrude_sweep intrude_rft CLI11::CLI11)

# MPI for `mpirun -np K intrude sweep` (optional: without it sweeps run on one machine).
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(intrude PRIVATE MPI::MPI_CXX)
  target_compile_definitions(intrude PRIVATE INTRUDE_HAVE_MPI)
endif()
