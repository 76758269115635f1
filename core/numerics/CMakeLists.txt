# Numeric kernels shared by several plugins (PSO update, ...). No dependency on the runtime, so a
# plugin links it statically and stays self-contained.
file(GLOB_RECURSE numerics_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cicada_numerics STATIC ${numerics_sources})
add_library(cicada::numerics ALIAS cicada_numerics)
target_include_directories(cicada_numerics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cicada_numerics PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt)  # NLopt: SLSQP of nmpc.cpp
set_target_properties(cicada_numerics PROPERTIES CXX_VISIBILITY_PRESET hidden)
