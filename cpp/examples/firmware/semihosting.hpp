/// @file semihosting.hpp
/// Output and exit through ARM semihosting (startup.cpp): QEMU's -semihosting prints to its
/// stdout and exits with the status; on hardware, a debugger with semihosting enabled.
#pragma once

namespace semihosting {

/// Writes a NUL-terminated string to the host's console.
void write(const char* text) noexcept;
/// Ends the program: status 0 is success, anything else failure (QEMU exits with 0 or 1).
[[noreturn]] void exit(int status) noexcept;

}  // namespace semihosting
