#pragma once
/// \file
/// SHA-256 (FIPS 180-4) of a byte string, as 64 lower-case hex digits: the report's provenance
/// names the config by it.

#include <string>
#include <string_view>

namespace tricept::app {

std::string sha256_hex(std::string_view bytes);

}  // namespace tricept::app
