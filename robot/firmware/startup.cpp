// Start-up of the firmware images on the MPS2 AN500 (Cortex-M7 with a double-precision FPU):
// the vector table, .data copied and .bss cleared, the FPU switched on before any
// floating-point instruction, newlib's semihosting handles, static constructors, main, and
// firmware_main's return value as the exit status (semihosting SYS_EXIT: qemu's exit status).
// A program defines firmware_main, not main (which C++ does not let the startup call).
#include <cstdint>
#include <cstdlib>

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
void __libc_init_array();
void initialise_monitor_handles();
int firmware_main();
void _exit(int);

// What crti.o would give __libc_init_array (no start files here).
void _init() {}
void _fini() {}

[[noreturn]] void Reset_Handler() {
  // CPACR: full access to CP10 and CP11 (the FPU); without it the first VFP instruction faults.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88) |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *s = &_sidata, *d = &_sdata; d < &_edata;) *d++ = *s++;
  for (std::uint32_t* d = &_sbss; d < &_ebss;) *d++ = 0;
  initialise_monitor_handles();
  __libc_init_array();
  std::exit(firmware_main());
  for (;;) {
  }
}

// A fault ends the run with status 3 instead of hanging the emulator.
[[noreturn]] void Fault_Handler() {
  _exit(3);
  for (;;) {
  }
}
}

// The vector table: initial stack pointer, reset, then NMI, HardFault, MemManage, BusFault and
// UsageFault (in assembly: the addresses are link-time constants, never a constructor's work).
__asm__(
    ".section .isr_vector,\"a\",%progbits\n"
    ".word _estack\n"
    ".word Reset_Handler\n"
    ".rept 5\n"
    ".word Fault_Handler\n"
    ".endr\n"
    ".text\n");
