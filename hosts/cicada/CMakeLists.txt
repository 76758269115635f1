# The cicada command. It links the runtime only: every component comes from a plugin library.
# The templates of `cicada new` (sdk/scaffold/) are compiled in, regenerated when one changes.
set(scaffold_dir ${PROJECT_SOURCE_DIR}/sdk/scaffold)
set(scaffold_files CMakeLists.txt)
foreach(kind plant controller model trajectory objective optimizer)
  list(APPEND scaffold_files ${kind}/plugin.cpp ${kind}/experiment.json)
endforeach()
list(TRANSFORM scaffold_files PREPEND ${scaffold_dir}/ OUTPUT_VARIABLE scaffold_paths)
set(scaffold_cpp ${CMAKE_CURRENT_BINARY_DIR}/scaffold_templates.cpp)
add_custom_command(OUTPUT ${scaffold_cpp}
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${scaffold_dir} -DOUTPUT=${scaffold_cpp}
          "-DFILES=${scaffold_files}" -P ${scaffold_dir}/embed.cmake
  DEPENDS ${scaffold_paths} ${scaffold_dir}/embed.cmake
  COMMENT "Embedding the cicada new templates"
  VERBATIM)

add_executable(cicada main.cpp run_command.cpp scaffold.cpp ${scaffold_cpp})
target_include_directories(cicada PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cicada PRIVATE CICADA_VERSION="${PROJECT_VERSION}"
                                          CICADA_INSTALL_CMAKEDIR="${CMAKE_INSTALL_LIBDIR}/cmake/cicada")
target_link_libraries(cicada PRIVATE cicada::runtime CLI11::CLI11)
# export-fmu (docs/fmi.md, "Export"): needs core/fmi's archive writer (libzip) and the FMU binary.
if(TARGET cicada_fmi AND TARGET cicada_fmu_shim)
  target_sources(cicada PRIVATE export_fmu.cpp fmu_export_shape.cpp fmu_model_description.cpp tuned_parameters.cpp)
  target_link_libraries(cicada PRIVATE cicada::fmi cicada::fmu_manifest)
  target_compile_definitions(cicada PRIVATE CICADA_HAVE_FMU_EXPORT)
  add_dependencies(cicada cicada_fmu_shim)
endif()
install(TARGETS cicada RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
