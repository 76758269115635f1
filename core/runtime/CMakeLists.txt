# The host runtime: plugin loading, experiment graphs, simulation, tuning, results.
# src/ has one folder per concept: config, plugins, graph, simulation, tasks, results
# (src/README.md maps them). Private headers are included by their folder: "tasks/checkpoint.hpp".
file(GLOB_RECURSE runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cicada_runtime STATIC ${runtime_sources})
add_library(cicada::runtime ALIAS cicada_runtime)
target_include_directories(cicada_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cicada_runtime
  PUBLIC cicada::sdk cicada::numerics nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE Boost::filesystem Boost::headers SUNDIALS::cvode_shared SUNDIALS::arkode_shared
          SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared ${CMAKE_DL_LIBS})
target_link_libraries(cicada_runtime PRIVATE cicada::digest)  # provenance: plugin libraries' SHA-256

# Provenance (results/provenance.cpp): the version, build commit and compiler, in a header that a
# target regenerates at every build (only when its text changes), so a commit after configure shows.
set(_cicada_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(cicada_build_provenance
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_cicada_generated}/build_provenance.hpp
          -DVERSION=${PROJECT_VERSION} -DCOMPILER_ID=${CMAKE_CXX_COMPILER_ID}
          -DCOMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_provenance.cmake
  BYPRODUCTS ${_cicada_generated}/build_provenance.hpp
  VERBATIM)
add_dependencies(cicada_runtime cicada_build_provenance)
target_include_directories(cicada_runtime PRIVATE ${_cicada_generated})

# sunlinsol_klu.h includes <klu.h>, which Debian's libsuitesparse-dev puts under suitesparse/.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
target_include_directories(cicada_runtime PRIVATE ${KLU_INCLUDE_DIR})

# Loop kernels (loop_kernel.cpp) are compiled at run time with the compiler and optimisation
# flags of this build, so that their floating-point code is the generic loop's.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _cicada_build_type)
set(_cicada_kernel_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cicada_build_type}}")
if(CICADA_NATIVE)
  string(APPEND _cicada_kernel_flags " -march=native")
endif()
string(JOIN " " _cicada_sanitizer_flags ${CICADA_SANITIZER_FLAGS})
string(APPEND _cicada_kernel_flags " ${_cicada_sanitizer_flags}")
string(STRIP "${_cicada_kernel_flags}" _cicada_kernel_flags)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/graph/loop_kernel.cpp PROPERTIES COMPILE_DEFINITIONS
  "CICADA_LOOP_KERNEL_CXX=\"${CMAKE_CXX_COMPILER}\";CICADA_LOOP_KERNEL_FLAGS=\"${_cicada_kernel_flags}\"")
