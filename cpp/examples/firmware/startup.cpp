/// @file startup.cpp
/// The image's start: the Cortex-M vector table, the reset handler (FPU on, .data copied, .bss
/// zeroed, static constructors, firmware_main), the heap for malloc (_sbrk) and semihosting output
/// and exit (ARM semihosting through `bkpt 0xab`: QEMU's -semihosting, a debugger on hardware).
#include <cerrno>
#include <cstddef>
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
// Linker script symbols (mps2_an500.ld).
extern std::uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[];
extern std::uint8_t __heap_start[], __heap_end[];
extern const std::uint8_t _estack[];
void __libc_init_array();  // newlib: runs .preinit_array and .init_array
int firmware_main();       // firmware.cpp

[[noreturn]] void Reset_Handler();
[[noreturn]] void Default_Handler();
}

namespace semihosting {

namespace {
constexpr int kSysWrite0 = 0x04;  // write a NUL-terminated string to the debug console
constexpr int kSysExit = 0x18;    // report an exception to the debugger: here, the end
constexpr std::uintptr_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit: status 0
constexpr std::uintptr_t kRunTimeError = 0x20023;     // ADP_Stopped_RunTimeErrorUnknown: 1

int call(int op, const void* arg) noexcept {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
}  // namespace

void write(const char* text) noexcept { call(kSysWrite0, text); }

[[noreturn]] void exit(int status) noexcept {
  const std::uintptr_t reason = status == 0 ? kApplicationExit : kRunTimeError;
  call(kSysExit, reinterpret_cast<const void*>(reason));
  for (;;) {
  }
}

}  // namespace semihosting

extern "C" {

// The vector table: initial stack pointer, reset, then the system exceptions (NMI, HardFault,
// MemManage, BusFault, UsageFault, 4 reserved, SVCall, DebugMonitor, reserved, PendSV,
// SysTick). No peripheral interrupts are enabled.
using Handler = void (*)();
__attribute__((section(".isr_vector"), used)) const Handler g_vectors[16] = {
    reinterpret_cast<Handler>(reinterpret_cast<std::uintptr_t>(_estack)),
    Reset_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,
    Default_Handler,
    nullptr,
    Default_Handler,
    Default_Handler,
};

void Reset_Handler() {
  // Full access to CP10/CP11 (the FPU) before the first floating-point instruction.
  volatile std::uint32_t& cpacr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U);
  cpacr = cpacr | (0xFU << 20U);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *src = _sidata, *dst = _sdata; dst < _edata;) *dst++ = *src++;
  for (std::uint32_t* dst = _sbss; dst < _ebss;) *dst++ = 0U;
  __libc_init_array();
  semihosting::exit(firmware_main());
}

void Default_Handler() {
  semihosting::write("fault\n");
  semihosting::exit(1);
}

// newlib's malloc takes memory from here: the RAM between .bss and the stack.
void* _sbrk(std::ptrdiff_t incr) {
  static std::uint8_t* brk = __heap_start;
  if (incr > __heap_end - brk || incr < __heap_start - brk) {
    errno = ENOMEM;
    return reinterpret_cast<void*>(-1);
  }
  std::uint8_t* const old = brk;
  brk += incr;
  return old;
}

// abort() and exit() end here.
void _exit(int status) { semihosting::exit(status); }

// -nostartfiles: no crti/crtn; __libc_init_array calls _init (nothing to do on ARM EABI).
void _init() {}
void _fini() {}

}  // extern "C"
