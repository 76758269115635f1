// SHA-256 through OpenSSL's EVP digest interface (libcrypto): a well-kept implementation rather
// than one of our own.
#include "cicada/digest/sha256.hpp"

#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include <openssl/evp.h>

namespace cicada::digest {
namespace {

using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

DigestContext NewSha256() {
  DigestContext ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw DigestError("SHA-256: OpenSSL could not start a digest");
  return ctx;
}

std::string HexOf(EVP_MD_CTX* ctx) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_DigestFinal_ex(ctx, digest, &n) != 1) throw DigestError("SHA-256: OpenSSL could not finish a digest");
  std::string hex(2 * n, '0');
  for (unsigned int i = 0; i < n; ++i) std::snprintf(&hex[2 * i], 3, "%02x", digest[i]);
  return hex;
}

}  // namespace

std::string sha256_hex(const void* data, std::size_t size) {
  DigestContext ctx = NewSha256();
  EVP_DigestUpdate(ctx.get(), data, size);
  return HexOf(ctx.get());
}

std::string sha256_of_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DigestError(file.string() + ": cannot be read");
  DigestContext ctx = NewSha256();
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw DigestError(file.string() + ": cannot be read");
  return HexOf(ctx.get());
}

}  // namespace cicada::digest
