#pragma once
// SHA-256 (FIPS 180-4), to key the unpack cache by an archive's content: the same archive under
// another name or path shares its folder, an edited archive gets a new one.
#include <cstddef>
#include <filesystem>
#include <string>

namespace cicada::fmi {

// Lower-case hex digest of a byte string.
std::string sha256_hex(const void* data, std::size_t size);

// Lower-case hex digest of a file's bytes; throws FmuError naming the file if it cannot be read.
std::string sha256_of_file(const std::filesystem::path& file);

}  // namespace cicada::fmi
