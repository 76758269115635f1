cicada_add_plugin(mpc_pid SOURCES mpc_pid.cpp LIBRARIES cicada::numerics)
