#pragma once
// SHA-256 digests (FIPS 180-4), as lower-case hex: the fingerprint of input files in provenance
// and the stable key of a study point. Computed by OpenSSL's libcrypto (Debian libssl-dev).
#include <string>
#include <string_view>

namespace ddem {

/// SHA-256 of `bytes`, 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

}  // namespace ddem
