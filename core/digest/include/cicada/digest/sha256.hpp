#pragma once
// SHA-256 (FIPS 180-4): the content key of an FMU's unpack cache (core/fmi) and the fingerprint
// of each plugin library in a run's provenance (core/runtime).
#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace cicada::digest {

// A digest that could not be made: the text names the file (or says OpenSSL failed).
class DigestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Lower-case hex digest of a byte string.
std::string sha256_hex(const void* data, std::size_t size);

// Lower-case hex digest of a file's bytes; throws DigestError naming the file if it cannot be read.
std::string sha256_of_file(const std::filesystem::path& file);

}  // namespace cicada::digest
