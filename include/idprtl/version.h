#pragma once
namespace idprtl {
inline constexpr const char* kVersion = "0.1.0";
}
