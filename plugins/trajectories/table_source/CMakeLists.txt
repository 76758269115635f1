cicada_add_plugin(table_source SOURCES table_source.cpp LIBRARIES cicada::numerics)
