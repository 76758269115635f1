# Plugins that exist for the tests: they fail, diverge or get refused on purpose. They build into
# build/tests/plugins, outside the built-in plugin folder, and are never installed.
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR})
cicada_add_plugin(test_probe SOURCES probe/probe.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# A discrete lag exported twice, with the ABI 1.2 table and cut back to 1.1 (no advance).
cicada_add_plugin(test_lag SOURCES lag/lag.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# A stiff chain that gives its Jacobian pattern (ABI 1.3), for the sparse linear solver.
cicada_add_plugin(test_chain SOURCES chain/chain.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# A controller that predicts through a model slot, and a model service exported with the ABI 1.4
# table and cut back to 1.3 (ABI 1.4, docs/model-services.md).
cicada_add_plugin(test_predictor SOURCES predictor/predictor.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# A plant whose ports, states and parameters come from the .shape file it opens (ABI 1.5,
# configured_descriptor), written against the raw table. In shaped/, loaded by the tests that use it.
cicada_add_plugin(test_shaped SOURCES shaped/shaped.cpp OUTPUT_DIRECTORY ${test_plugin_dir}/shaped NO_INSTALL)
# A bouncing ball with a state event, a reinitialised state and a time event (ABI 1.6, events).
cicada_add_plugin(test_bouncer SOURCES bouncer/bouncer.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# The refused ones go to refused/, so that loading the test folder itself succeeds.
# A plain C99 plugin that claims a future major ABI version.
cicada_add_plugin(test_bad_abi SOURCES bad_abi/bad_abi.c OUTPUT_DIRECTORY ${test_plugin_dir}/refused NO_INSTALL)
# A shared library without the entry symbol.
add_library(cicada_test_no_entry MODULE no_entry/no_entry.c)
set_target_properties(cicada_test_no_entry PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${test_plugin_dir}/refused)
# A block that segfaults, aborts or hangs inside an evaluation, or aborts in its destructor or at
# unload (the isolation mode and the commit order, docs/experiments.md).
cicada_add_plugin(test_crash SOURCES crash/crash.cpp OUTPUT_DIRECTORY ${test_plugin_dir} NO_INSTALL)
# Libraries the loader must skip, naming the fault: one per fault of bad_descriptor.c (chosen by
# BAD_DESCRIPTOR), and a C++ one whose Declare() throws. In broken/, away from the folders the
# tests load whole.
set(broken_plugins cicada_plugin_test_throwing_declare)
cicada_add_plugin(test_throwing_declare SOURCES throwing_declare/throwing_declare.cpp
  OUTPUT_DIRECTORY ${test_plugin_dir}/broken NO_INSTALL)
foreach(fault RANGE 1 16)
  cicada_add_plugin(test_bad_descriptor_${fault} SOURCES bad_descriptor/bad_descriptor.c
    OUTPUT_DIRECTORY ${test_plugin_dir}/broken NO_INSTALL)
  target_compile_definitions(cicada_plugin_test_bad_descriptor_${fault} PRIVATE BAD_DESCRIPTOR=${fault})
  list(APPEND broken_plugins cicada_plugin_test_bad_descriptor_${fault})
endforeach()
add_custom_target(cicada_test_plugins DEPENDS cicada_plugin_test_crash ${broken_plugins} cicada_plugin_test_probe cicada_plugin_test_predictor cicada_plugin_test_lag cicada_plugin_test_chain cicada_plugin_test_bouncer cicada_plugin_test_shaped cicada_plugin_test_bad_abi cicada_test_no_entry)
