cicada_add_plugin(backstepping SOURCES backstepping.cpp LIBRARIES cicada::numerics)
# common/quadrotor_controller.hpp: the ports and helpers of the quadrotor controllers.
target_include_directories(cicada_plugin_backstepping PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
