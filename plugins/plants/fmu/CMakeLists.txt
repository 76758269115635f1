# The fmu plant (docs/fmi.md): an FMU as a component, through core/fmi. Skipped where cicada_fmi is
# (libzip, pugixml or libcrypto missing).
if(NOT TARGET cicada_fmi)
  message(STATUS "plugin fmu: not built (it needs cicada_fmi; see core/fmi/CMakeLists.txt)")
  return()
endif()
cicada_add_plugin(fmu SOURCES fmu_settings.cpp fmu_shape.cpp fmu_plant.cpp fmu_table.cpp LIBRARIES cicada::fmi)
