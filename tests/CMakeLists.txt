# Three doctest executables, each registered test case by test case with ctest:
#   numerics_tests  kernels alone (tests/numerics/*.cpp)
#   abi_tests       plugins driven through the raw C ABI (tests/abi/*.cpp)
#   runtime_tests   loader, graph, simulator, driver, CLI (tests/runtime/*.cpp)
find_package(doctest REQUIRED)
include(doctest)

get_property(all_plugins GLOBAL PROPERTY CICADA_PLUGIN_TARGETS)

add_subdirectory(sdk)      # the out-of-tree template, built against an installed SDK
add_subdirectory(plugins)  # plugins that exist only to be refused or to fail on purpose

# doctest_discover_tests cuts a test's name at each ';' into pieces that match no test, and a
# ctest entry that runs no test passes: such a test never runs. Refuse the name at configure time.
function(cicada_refuse_semicolon_names)
  foreach(_src ${ARGN})
    file(STRINGS ${_src} _named REGEX "TEST_CASE\\(\"[^\"]*[;]")
    if(_named)
      message(FATAL_ERROR "${_src}: a TEST_CASE name holds ';', which ctest would split (use ','): ${_named}")
    endif()
  endforeach()
endfunction()

file(GLOB numerics_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/numerics/*.cpp)
cicada_refuse_semicolon_names(${numerics_test_sources})
add_executable(numerics_tests doctest_main.cpp ${numerics_test_sources})
target_link_libraries(numerics_tests PRIVATE cicada::numerics doctest::doctest)
target_compile_definitions(numerics_tests PRIVATE CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # fuzzing reproducers
doctest_discover_tests(numerics_tests TEST_PREFIX "numerics/")

file(GLOB abi_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/abi/*.cpp)
if(abi_test_sources)
  cicada_refuse_semicolon_names(${abi_test_sources})
  add_executable(abi_tests doctest_main.cpp ${abi_test_sources})
  target_link_libraries(abi_tests PRIVATE cicada::sdk cicada::numerics doctest::doctest ${CMAKE_DL_LIBS})
  target_compile_definitions(abi_tests PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}")
  add_dependencies(abi_tests ${all_plugins})
  doctest_discover_tests(abi_tests TEST_PREFIX "abi/")
endif()

# The definitions and dependencies every runtime test executable needs.
function(cicada_runtime_test_target target)
  target_link_libraries(${target} PRIVATE cicada::runtime doctest::doctest)
  target_compile_definitions(${target} PRIVATE
    CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}"
    CICADA_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
    CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CICADA_CLI="$<TARGET_FILE:cicada>")
  add_dependencies(${target} ${all_plugins} cicada cicada_test_plugins)
endfunction()

file(GLOB runtime_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/*.cpp)
if(runtime_test_sources)
  cicada_refuse_semicolon_names(${runtime_test_sources})
  add_executable(runtime_tests doctest_main.cpp ${runtime_test_sources})
  cicada_runtime_test_target(runtime_tests)
  # Private headers of the runtime, for the tests of rules kept private (test_hand_out.cpp).
  target_include_directories(runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/runtime/src)
  doctest_discover_tests(runtime_tests TEST_PREFIX "runtime/")
endif()

# Scripts under scripts/ that have tests of their own (Python's unittest, standard library only).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME scripts/ieee123_plots COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_ieee123_plots.py)
  add_test(NAME scripts/bsm1_scripts COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_bsm1_scripts.py)
  # The tree's shape (docs/architecture.md): numerics by domain, no grab-bag file names, the layering.
  add_test(NAME scripts/source_layout COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_source_layout.py)
  # SIGTERM / SIGHUP through the CLI: a tiny-max_step run stops, a second signal ends at once, the refusal.
  add_test(NAME scripts/stop_signals COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_stop_signals.py)
  set_tests_properties(scripts/stop_signals PROPERTIES ENVIRONMENT
    "CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # Provenance in metrics.json, config.resolved.json and comparison.md; tuned.json; the results index (issue 25).
  # One rule for relative paths, one error for a misnamed input; the reverse-acting PID on the CSTR.
  foreach(_case provenance tuned_config relative_paths cstr_ca_pid results_index)
    add_test(NAME scripts/${_case} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_${_case}.py)
    set_tests_properties(scripts/${_case} PROPERTIES ENVIRONMENT
      "CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  # cicada export-fmu (docs/fmi.md, "Export"): the round trip through the fmu component, the binary via ctypes.
  if(TARGET cicada_fmu_shim AND TARGET cicada_fmi)
    add_test(NAME scripts/export_fmu COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_export_fmu.py)
    # A sanitized FMU binary cannot be loaded by the plain interpreter (its ctypes tests are skipped).
    if(CICADA_SANITIZER_FLAGS)
      set(_sanitized 1)
    else()
      set(_sanitized 0)
    endif()
    set_tests_properties(scripts/export_fmu PROPERTIES ENVIRONMENT
      "CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR};CICADA_SANITIZED=${_sanitized}")
  endif()
  # report.html in headless Chromium (docs/report.md), label browser; skipped (77) with a note
  # where chromium is not installed (./.ci/setup --tests installs it). Screenshots: build/tests/.
  foreach(_case Tune Compare Simulate Fit)
    add_test(NAME browser/report${_case} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_report_browser.py ${_case})
    set_tests_properties(browser/report${_case} PROPERTIES LABELS browser SKIP_RETURN_CODE 77 ENVIRONMENT
      "CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR};CICADA_SCREENSHOT_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
  # cicada-mpi (docs/mpi.md), label mpi; skipped (77) with a message where MPI was not found.
  if(TARGET cicada-mpi)
    set(_cicada_mpi $<TARGET_FILE:cicada-mpi>)
    add_dependencies(runtime_tests cicada-mpi)
  else()
    set(_cicada_mpi "")
  endif()
  foreach(_case TestTune TestTuneClosedLoop TestShaped TestFmu TestCompare TestFaults TestStaging TestIsolation TestStopsAndCommands TestStartUpCheck)
    add_test(NAME mpi/${_case} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_mpi.py ${_case})
    set_tests_properties(mpi/${_case} PROPERTIES LABELS mpi SKIP_RETURN_CODE 77 ENVIRONMENT
      "CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_MPI=${_cicada_mpi};MPIEXEC=${MPIEXEC_EXECUTABLE};CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR};CICADA_TEST_PLUGIN_DIR=${CMAKE_CURRENT_BINARY_DIR}/plugins")
  endforeach()
endif()

# The Python module (python/), run by the interpreter it was built for, with the CLI to compare.
if(TARGET cicada_python)
  add_test(NAME python/module COMMAND ${CICADA_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py)
  set_tests_properties(python/module PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:cicada_python>;CICADA_CLI=$<TARGET_FILE:cicada>;CICADA_SOURCE_DIR=${PROJECT_SOURCE_DIR};CICADA_TEST_PLUGIN_DIR=${CMAKE_CURRENT_BINARY_DIR}/plugins")
  # The documented example runs as written (a plot file when matplotlib is there, text otherwise).
  add_test(NAME python/example_tune_quickstart
           COMMAND ${CICADA_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/docs/examples/tune_quickstart.py
                   ${CMAKE_CURRENT_BINARY_DIR}/tune_quickstart.png)
  set_tests_properties(python/example_tune_quickstart PROPERTIES ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:cicada_python>")
endif()

# The TSan stage (.ci/sanitize tsan) builds only the runtime test files that run work on several
# threads, not the whole runtime suite: a file with such tests belongs in this list.
if(CICADA_TSAN)
  add_executable(thread_tests doctest_main.cpp runtime/test_worker_pool.cpp runtime/test_tune.cpp
                              runtime/test_compare.cpp runtime/test_loop_kernel.cpp
                              runtime/test_optimizer_driver.cpp runtime/test_convergence_records.cpp
                              runtime/test_distribution.cpp runtime/test_concurrent_runs.cpp runtime/test_isolation.cpp
                              runtime/test_configured_shape_threads.cpp runtime/test_fmu_component_threads.cpp)
  cicada_runtime_test_target(thread_tests)
  doctest_discover_tests(thread_tests TEST_PREFIX "threads/")
endif()

# The FMU library (core/fmi, docs/fmi.md) and the project's own test FMUs (tests/fmus), built
# when libzip and pugixml were found. The Reference FMUs are read from ../shared/fmus beside the
# repository; the tests that need them say so and pass when it is absent.
if(TARGET cicada_fmi)
  add_subdirectory(fmus)
  file(GLOB fmi_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmi/*.cpp)
  add_executable(fmi_tests doctest_main.cpp ${fmi_test_sources})
  target_link_libraries(fmi_tests PRIVATE cicada::fmi doctest::doctest PkgConfig::LIBZIP)
  target_compile_definitions(fmi_tests PRIVATE
    CICADA_TEST_FMU_DIR="${CMAKE_CURRENT_BINARY_DIR}/fmus"
    CICADA_REFERENCE_FMU_DIR="${PROJECT_SOURCE_DIR}/../shared/fmus"
    CICADA_FMI_TEST_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/fmi_scratch")
  add_dependencies(fmi_tests cicada_test_fmus)
  doctest_discover_tests(fmi_tests TEST_PREFIX "fmi/")
  # The fmu plant plugin through its C table (tests/fmu_plugin), against the native cstr plugin.
  if(TARGET cicada_plugin_fmu)
    file(GLOB fmu_plugin_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmu_plugin/*.cpp)
    cicada_refuse_semicolon_names(${fmu_plugin_test_sources})
    add_executable(fmu_plugin_tests doctest_main.cpp ${fmu_plugin_test_sources})
    target_link_libraries(fmu_plugin_tests PRIVATE cicada::fmi doctest::doctest PkgConfig::LIBZIP
      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
    target_compile_definitions(fmu_plugin_tests PRIVATE
      CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}"
      CICADA_TEST_FMU_DIR="${CMAKE_CURRENT_BINARY_DIR}/fmus"
      CICADA_REFERENCE_FMU_DIR="${PROJECT_SOURCE_DIR}/../shared/fmus"
      CICADA_FMI_TEST_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/fmu_plugin_scratch")
    add_dependencies(fmu_plugin_tests cicada_test_fmus cicada_plugin_fmu cicada_plugin_cstr)
    add_dependencies(runtime_tests cicada_test_fmus)  # test_fmu_component*.cpp run cstr.fmu and first_order.fmu
    if(TARGET thread_tests)
      add_dependencies(thread_tests cicada_test_fmus)
    endif()
    # The plugin unpacks into $XDG_CACHE_HOME/cicada/fmu: the build tree's, never the user's.
    doctest_discover_tests(fmu_plugin_tests TEST_PREFIX "fmu_plugin/"
      PROPERTIES ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_CURRENT_BINARY_DIR}/fmu_plugin_scratch/xdg")
  endif()
endif()
