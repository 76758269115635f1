add_subdirectory(numerics)
add_subdirectory(digest)   # SHA-256 (OpenSSL): the runtime's provenance and core/fmi's cache key
add_subdirectory(runtime)
add_subdirectory(fmi)     # optional: needs libzip-dev and libpugixml-dev
