# The project's own test FMUs, compiled and zipped at build time into ${CMAKE_CURRENT_BINARY_DIR}:
#   first_order.fmu             FMI 2.0, ME and CS: x' = -k x + u, y = x, a reset state event
#   first_order_no_do_step.fmu  the same without fmi2DoStep (the "missing function" test)
#   cstr.fmu                    FMI 2.0, ME and CS: the CSTR of plugins/plants/cstr (CS: RK4 inside)
#   first_order_dotted.fmu      first_order with u named inlet.u[1] and y named tank.der(h): names
#                               the runtime must reach whole (tests/runtime/test_fmu_component.cpp)
#   input_event.fmu             FMI 2.0, ME: an event indicator u - threshold of the input alone, a
#                               timer reset at each crossing (tests/runtime/test_events.cpp)
function(cicada_test_fmu fmu_name source model_description)
  set(stage ${CMAKE_CURRENT_BINARY_DIR}/${fmu_name})
  add_library(${fmu_name} SHARED ${source})
  target_include_directories(${fmu_name} PRIVATE ${PROJECT_SOURCE_DIR}/core/fmi/include)
  get_filename_component(identifier ${source} NAME_WE)
  set_target_properties(${fmu_name} PROPERTIES PREFIX "" OUTPUT_NAME ${identifier}
    C_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${stage}/binaries/linux64)
  target_link_libraries(${fmu_name} PRIVATE m)
  set(fmu ${CMAKE_CURRENT_BINARY_DIR}/${fmu_name}.fmu)
  add_custom_command(OUTPUT ${fmu}
    COMMAND ${CMAKE_COMMAND} -E copy ${model_description} ${stage}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E remove -f ${fmu}
    COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${fmu} --format=zip modelDescription.xml binaries
    DEPENDS ${fmu_name} ${model_description}
    COMMENT "Zipping the test FMU ${fmu_name}.fmu")
  add_custom_target(${fmu_name}_fmu ALL DEPENDS ${fmu})
  add_dependencies(cicada_test_fmus ${fmu_name}_fmu)
endfunction()

add_custom_target(cicada_test_fmus)
set(_first_order ${CMAKE_CURRENT_SOURCE_DIR}/first_order)
cicada_test_fmu(first_order ${_first_order}/first_order.c ${_first_order}/modelDescription.xml)
cicada_test_fmu(first_order_no_do_step ${_first_order}/first_order.c ${_first_order}/modelDescription.xml)
target_compile_definitions(first_order_no_do_step PRIVATE FIRST_ORDER_WITHOUT_DO_STEP)
cicada_test_fmu(cstr ${CMAKE_CURRENT_SOURCE_DIR}/cstr/cstr.c ${CMAKE_CURRENT_SOURCE_DIR}/cstr/modelDescription.xml)
file(READ ${_first_order}/modelDescription.xml _xml)
string(REPLACE "name=\"u\"" "name=\"inlet.u[1]\"" _xml "${_xml}")
string(REPLACE "name=\"y\"" "name=\"tank.der(h)\"" _xml "${_xml}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/first_order_dotted.xml "${_xml}")
cicada_test_fmu(first_order_dotted ${_first_order}/first_order.c ${CMAKE_CURRENT_BINARY_DIR}/first_order_dotted.xml)
cicada_test_fmu(input_event ${CMAKE_CURRENT_SOURCE_DIR}/input_event/input_event.c ${CMAKE_CURRENT_SOURCE_DIR}/input_event/modelDescription.xml)
