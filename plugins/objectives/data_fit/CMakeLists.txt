cicada_add_plugin(data_fit SOURCES data_fit.cpp LIBRARIES cicada::numerics)
