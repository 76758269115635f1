# The binary of an FMU that `cicada export-fmu` writes (docs/fmi.md, "Export"): FMI 2.0
# co-simulation over one component's plugin library, loaded from the FMU's resources/. It links
# only the SDK's C headers, nlohmann_json (header-only) and dl: no runtime, so that the FMU
# carries nothing but this file and the plugin library. Built into lib/cicada/fmu-export/, where
# the cicada command looks for it (beside lib/cicada/plugins).
add_library(cicada_fmu_shim MODULE fmi2_entry_points.cpp exported_component.cpp exported_component_run.cpp
            exported_component_values.cpp component_manifest.cpp resource_path.cpp)
target_include_directories(cicada_fmu_shim PRIVATE ${PROJECT_SOURCE_DIR}/core/fmi/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cicada_fmu_shim PRIVATE cicada::sdk nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
set_target_properties(cicada_fmu_shim PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/cicada/fmu-export)
# No undefined symbol may wait for the importer's process: an FMU binary is loaded by any tool.
# (Not under the sanitizers, whose runtime the executable provides.)
if(NOT CICADA_SANITIZER_FLAGS)
  target_link_options(cicada_fmu_shim PRIVATE -Wl,--no-undefined)
endif()
install(TARGETS cicada_fmu_shim LIBRARY DESTINATION lib/cicada/fmu-export)

# The manifest, for the exporter (cicada export-fmu) that writes it.
add_library(cicada_fmu_manifest STATIC component_manifest.cpp)
target_include_directories(cicada_fmu_manifest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cicada_fmu_manifest PUBLIC nlohmann_json::nlohmann_json)
set_target_properties(cicada_fmu_manifest PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(cicada::fmu_manifest ALIAS cicada_fmu_manifest)
