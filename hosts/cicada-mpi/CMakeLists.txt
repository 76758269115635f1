# cicada-mpi: the run command over MPI ranks (docs/mpi.md). Built only where CMake finds MPI;
# the runtime and the plain cicada command never link it.
add_executable(cicada-mpi main.cpp mpi_transport.cpp ${PROJECT_SOURCE_DIR}/hosts/cicada/run_command.cpp)
target_include_directories(cicada-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hosts/cicada)
target_link_libraries(cicada-mpi PRIVATE cicada::runtime CLI11::CLI11 MPI::MPI_C)
# The C API only: mpi.h would otherwise pull in the (removed from MPI-3) C++ bindings.
target_compile_definitions(cicada-mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
install(TARGETS cicada-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
