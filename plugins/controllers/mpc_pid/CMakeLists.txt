cicada_add_plugin(mpc_pid SOURCES mpc_pid.cpp LIBRARIES cicada::numerics)
# common/quadrotor_controller.hpp: the ports and helpers of the quadrotor controllers.
target_include_directories(cicada_plugin_mpc_pid PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
