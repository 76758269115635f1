# Reading FMUs (FMI 2.0 and 3.0): unpacking, the model description, the binary, instances for
# co-simulation and model exchange. No dependency on the runtime: the fmu plugin, `cicada
# describe` and export all link it (docs/fmi.md).
# libzip through pkg-config: Debian's CMake config for it names the zipcmp tools, which
# libzip-dev does not install.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET GLOBAL libzip)  # GLOBAL: tests/fmi makes archives too
endif()
find_package(pugixml QUIET)
if(NOT LIBZIP_FOUND OR NOT pugixml_FOUND)
  message(STATUS "cicada_fmi: not built (install libzip-dev and libpugixml-dev; .ci/setup does)")
  return()
endif()
file(GLOB fmi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cicada_fmi STATIC ${fmi_sources})
add_library(cicada::fmi ALIAS cicada_fmi)
target_include_directories(cicada_fmi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cicada_fmi PUBLIC cicada::sdk cicada::digest PRIVATE PkgConfig::LIBZIP pugixml::pugixml ${CMAKE_DL_LIBS})  # digest: the SHA-256 cache key
set_target_properties(cicada_fmi PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_subdirectory(export)  # the binary of `cicada export-fmu`
