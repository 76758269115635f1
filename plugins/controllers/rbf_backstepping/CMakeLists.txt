# Shares the block side of the law with backstepping (backstepping_block.hpp) and the law itself
# with it through cicada::numerics (backstepping_law.hpp); the ports and helpers of the quadrotor
# controllers come from common/quadrotor_controller.hpp.
cicada_add_plugin(rbf_backstepping SOURCES rbf_backstepping.cpp LIBRARIES cicada::numerics)
target_include_directories(cicada_plugin_rbf_backstepping PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/../backstepping ${CMAKE_CURRENT_SOURCE_DIR}/..
  ${CMAKE_CURRENT_SOURCE_DIR}/../..)  # models/common/model_file.hpp: the model-file loader
