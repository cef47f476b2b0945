#include "core/digest.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace ddem {

std::string sha256_hex(std::string_view bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256: libcrypto's EVP_Digest failed");
  static const char* const kHex = "0123456789abcdef";
  std::string out(2 * len, '0');
  for (unsigned int k = 0; k < len; ++k) {
    out[2 * k] = kHex[md[k] >> 4];
    out[2 * k + 1] = kHex[md[k] & 15];
  }
  return out;
}

}  // namespace ddem
