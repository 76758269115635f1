cicada_add_plugin(rbf_model SOURCES rbf_model.cpp LIBRARIES cicada::numerics)
# common/model_file.hpp: loading and checking a model file, shared by the model blocks.
target_include_directories(cicada_plugin_rbf_model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
