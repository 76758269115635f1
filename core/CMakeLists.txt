add_subdirectory(numerics)
add_subdirectory(runtime)
add_subdirectory(fmi)     # optional: needs libzip-dev and libpugixml-dev
