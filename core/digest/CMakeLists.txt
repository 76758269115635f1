# SHA-256 through OpenSSL's EVP interface (libcrypto), shared by the runtime (provenance: the
# digest of every plugin library a run used) and core/fmi (the unpack cache's key). Its own
# library because core/fmi is optional and the runtime must not depend on it.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # libssl-dev
add_library(cicada_digest STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/sha256.cpp)
add_library(cicada::digest ALIAS cicada_digest)
target_include_directories(cicada_digest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cicada_digest PRIVATE OpenSSL::Crypto)
target_compile_features(cicada_digest PUBLIC cxx_std_17)
set_target_properties(cicada_digest PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
