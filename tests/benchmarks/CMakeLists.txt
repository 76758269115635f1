# Benchmarks: plain timing harnesses that print measured figures as ratios against a baseline run
# in the same process. Built with the project, never run by ctest (run them with
# tests/benchmarks/run_all.sh).
add_executable(bench_plugin_boundary bench_plugin_boundary.cpp)
target_link_libraries(bench_plugin_boundary PRIVATE cicada::runtime)
target_compile_definitions(bench_plugin_boundary PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}")
add_dependencies(bench_plugin_boundary cicada_plugin_narx cicada_plugin_pid cicada_plugin_sine)

add_executable(bench_tune_threads bench_tune_threads.cpp)
target_link_libraries(bench_tune_threads PRIVATE cicada::runtime)
target_compile_definitions(bench_tune_threads PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}"
  CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The isolation mode's overhead per evaluation against in-process workers (docs/performance.md).
add_executable(bench_isolation bench_isolation.cpp)
target_link_libraries(bench_isolation PRIVATE cicada::runtime)
target_compile_definitions(bench_isolation PRIVATE CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The MPC-PID quadrotor flight and a full Table 12 CPSO tuning (docs/performance.md).
add_executable(bench_mpc_pid_flight bench_mpc_pid_flight.cpp)
target_link_libraries(bench_mpc_pid_flight PRIVATE cicada::runtime)
target_compile_definitions(bench_mpc_pid_flight PRIVATE CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_mpc_pid_flight cicada_plugin_mpc_pid cicada_plugin_pid_cascade cicada_plugin_quadrotor
  cicada_plugin_quadrotor_references cicada_plugin_cpso)

add_executable(bench_fuzzy_means bench_fuzzy_means.cpp)
target_link_libraries(bench_fuzzy_means PRIVATE cicada::numerics)

# Side by side with pagmo2's pso_gen: only when pagmo is installed (Debian: libpagmo-dev). Nothing
# else uses pagmo; without it this target is simply not built.
find_package(Pagmo QUIET)
if(Pagmo_FOUND AND TARGET Pagmo::pagmo)
  add_executable(bench_pagmo bench_pagmo.cpp)
  target_link_libraries(bench_pagmo PRIVATE cicada::runtime Pagmo::pagmo)
  target_compile_definitions(bench_pagmo PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}"
    CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(bench_pagmo cicada_plugin_pso cicada_plugin_test_functions)
endif()

# The boundary ratio taken apart: the runtime against host loops written by hand for the same graph.
add_executable(bench_host_loop bench_host_loop.cpp)
target_link_libraries(bench_host_loop PRIVATE cicada::runtime)
target_compile_definitions(bench_host_loop PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}")
add_dependencies(bench_host_loop cicada_plugin_narx cicada_plugin_pid cicada_plugin_sine)

# One IEEE 123 ORPF fitness evaluation: kernel, through the runtime, and the sweep alone (docs/ieee123.md).
add_executable(bench_ieee123 bench_ieee123.cpp)
target_link_libraries(bench_ieee123 PRIVATE cicada::runtime cicada::numerics)
target_compile_definitions(bench_ieee123 PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}")
add_dependencies(bench_ieee123 cicada_plugin_ieee123_orpf)

# BSM1, 14 days of dry-weather influent through the runtime (docs/bsm1.md, speed).
add_executable(bench_bsm1 bench_bsm1.cpp)
target_link_libraries(bench_bsm1 PRIVATE cicada::runtime)
target_compile_definitions(bench_bsm1 PRIVATE CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_bsm1 cicada_plugin_bsm1 cicada_plugin_table_source)

# The linear-solver alternatives for BSM1 with CVODE called directly on the kernel: the figures
# behind the Jacobian-entry design in docs/bsm1.md.
add_executable(bench_bsm1_solvers bench_bsm1_solvers.cpp)
target_link_libraries(bench_bsm1_solvers PRIVATE cicada::numerics SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixsparse_shared
  SUNDIALS::sunlinsolklu_shared)
target_compile_definitions(bench_bsm1_solvers PRIVATE CICADA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The CSTR NMPC step with two ASFM models (issue 12's speed target) and its gradient ratio (docs/nmpc.md).
add_executable(bench_nmpc bench_nmpc.cpp)
target_link_libraries(bench_nmpc PRIVATE cicada::numerics)

# What a model-service call costs: rbf_model's predict and jacobian through its C table (ABI 1.4).
add_executable(bench_model_service bench_model_service.cpp)
target_link_libraries(bench_model_service PRIVATE cicada::runtime)
target_compile_definitions(bench_model_service PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}")
add_dependencies(bench_model_service cicada_plugin_rbf_model)

# An FMU against the native plugin with the same equations (docs/fmi.md, the measurements).
if(TARGET cicada_plugin_fmu AND TARGET cstr_fmu)  # cstr_fmu is built by tests/fmus: none without the tests
  add_executable(bench_fmu bench_fmu.cpp)
  target_link_libraries(bench_fmu PRIVATE cicada::fmi cicada::runtime ${CMAKE_DL_LIBS})
  target_compile_definitions(bench_fmu PRIVATE CICADA_PLUGIN_DIR="${CICADA_PLUGIN_OUTPUT_DIR}"
    CICADA_TEST_FMU_DIR="${PROJECT_BINARY_DIR}/tests/fmus")
  add_dependencies(bench_fmu cicada_plugin_fmu cicada_plugin_cstr cstr_fmu)
endif()
