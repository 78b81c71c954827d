#pragma once
/// \file
/// Library version.

namespace tricept {
inline constexpr const char* kVersion = "0.1.0";
}
