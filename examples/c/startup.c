/* Startup code of the C example: the vector table, and a reset handler that copies the
 * initialised data to RAM, zeroes the rest, enables the FPU where there is one (the float
 * library is built for the hard-float ABI), and calls main. */
#include <stdint.h>

extern uint32_t _data_start, _data_end, _data_load, _bss_start, _bss_end;
int main(void);
void reset_handler(void);
void ce150_example_exit(int ok);

static void fault_handler(void) { ce150_example_exit(0); }

/* After the initial stack pointer, which the linker script puts first. */
__attribute__((section(".vectors"), used)) static void (*const vectors[15])(void) = {
    reset_handler,
    fault_handler, /* NMI */
    fault_handler, /* HardFault */
    fault_handler, fault_handler, fault_handler, 0, 0, 0, 0,
    fault_handler, /* SVCall */
    fault_handler, 0,
    fault_handler, /* PendSV */
    fault_handler, /* SysTick (never enabled as an interrupt here) */
};

void reset_handler(void) {
  uint32_t *src = &_data_load, *dst = &_data_start;
  while (dst < &_data_end) *dst++ = *src++;
  for (dst = &_bss_start; dst < &_bss_end; dst++) *dst = 0;
#if defined(__ARM_FP)
  /* CPACR: full access to coprocessors 10 and 11 (the FPU). */
  *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20;
  __asm volatile("dsb\n\tisb");
#endif
  ce150_example_exit(main() == 0);
}
