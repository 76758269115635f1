cicada_add_plugin(pid_cascade SOURCES pid_cascade.cpp LIBRARIES cicada::numerics)
# common/quadrotor_controller.hpp: the ports and helpers of the quadrotor controllers.
target_include_directories(cicada_plugin_pid_cascade PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
