cicada_add_plugin(bsm1 SOURCES bsm1.cpp LIBRARIES cicada::numerics)
