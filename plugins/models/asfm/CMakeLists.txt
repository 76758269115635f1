cicada_add_plugin(asfm_model SOURCES asfm_model.cpp LIBRARIES cicada::numerics)
# common/model_file.hpp: loading and checking a model file, shared by the model blocks.
target_include_directories(cicada_plugin_asfm_model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
