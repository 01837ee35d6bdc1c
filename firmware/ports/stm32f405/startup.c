// SPDX-License-Identifier: Apache-2.0
// Vector table and reset: FPU on, .data copied, .bss zeroed, the stack
// painted (for the high-water mark), clocks up, then main().
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "clock.h"
#include "fault.h"
#include "hal_sys_stm32.h"
#include "isr.h"
#include "startup.h"
#include "stm32f405_regs.h"

int main(void);

// Symbols from stm32f405.ld.
extern uint32_t tfg_stack_bottom[];
extern uint32_t tfg_stack_top[];
extern uint32_t tfg_data_load[];
extern uint32_t tfg_data_start[];
extern uint32_t tfg_data_end[];
extern uint32_t tfg_bss_start[];
extern uint32_t tfg_bss_end[];

/// One handler slot of the vector table.
typedef void (*port_isr_t)(void);

/// The Cortex-M vector table: initial stack pointer, then 15 system exception slots and the IRQs.
typedef struct {
    uint32_t *initial_sp;       ///< loaded into MSP by the core at reset
    port_isr_t exceptions[15];  ///< reset .. SysTick (exception numbers 1..15)
    port_isr_t irqs[IRQ_COUNT]; ///< external interrupts 0..81
} port_vector_table_t;

#define PORT_ISR_WEAK(name) void isr_##name(void) __attribute__((weak, alias("isr_default")));
PORT_IRQ_LIST(PORT_ISR_WEAK)
PORT_ISR_WEAK(nmi)
PORT_ISR_WEAK(memmanage)
PORT_ISR_WEAK(busfault)
PORT_ISR_WEAK(usagefault)
PORT_ISR_WEAK(svcall)
PORT_ISR_WEAK(debugmon)
PORT_ISR_WEAK(pendsv)
PORT_ISR_WEAK(systick)

#define PORT_ISR_ENTRY(name) isr_##name,

/// The table the core reads at reset (placed at 0x08000000 by the linker script).
extern const port_vector_table_t port_vectors;
__attribute__((section(".isr_vector"), used)) const port_vector_table_t port_vectors = {
    .initial_sp = tfg_stack_top,
    .exceptions =
        {
            isr_reset,              // 1
            isr_nmi,                // 2
            isr_hardfault,          // 3
            isr_memmanage,          // 4
            isr_busfault,           // 5
            isr_usagefault,         // 6
            NULL, NULL, NULL, NULL, // 7..10 reserved
            isr_svcall,             // 11
            isr_debugmon,           // 12
            NULL,                   // 13 reserved
            isr_pendsv,             // 14
            isr_systick,            // 15
        },
    .irqs = {PORT_IRQ_LIST(PORT_ISR_ENTRY)},
};
_Static_assert(sizeof(port_vectors) == 4u * (16u + IRQ_COUNT), "vector table has 16 + 82 slots");

/// Stack fill pattern; the first word that differs is the deepest the stack has been.
#define PORT_STACK_PAINT 0x5AC3A55Cu

static size_t startup_words(const uint32_t *begin, const uint32_t *end)
{
    return ((uintptr_t)end - (uintptr_t)begin) / sizeof(uint32_t);
}

void isr_default(void)
{
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    fault_halt(FAULT_KIND_UNEXPECTED_IRQ, ipsr & 0x1FFu);
}

void isr_reset(void)
{
    hal_sys_boot_check(); // a restart into the ROM bootloader leaves from here
    // FPU first: with -mfloat-abi=hard the compiler may use s-registers anywhere.
    SCB_CPACR |= SCB_CPACR_CP10_CP11_FULL;
    __asm volatile("dsb\n isb" ::: "memory");

    memcpy(tfg_data_start, tfg_data_load,
           startup_words(tfg_data_start, tfg_data_end) * sizeof(uint32_t));
    memset(tfg_bss_start, 0, startup_words(tfg_bss_start, tfg_bss_end) * sizeof(uint32_t));

    // Paint the stack below the frame we run in (64 bytes of margin).
    uintptr_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    size_t paint = startup_words(tfg_stack_bottom, (const uint32_t *)(sp - 64u));
    for (size_t i = 0; i < paint; i++) {
        ((volatile uint32_t *)tfg_stack_bottom)[i] = PORT_STACK_PAINT;
    }

    SCB_VTOR = (uint32_t)(uintptr_t)&port_vectors;
    SCB_CCR |= SCB_CCR_DIV_0_TRP; // integer division by zero faults instead of giving 0

    clock_init();
    (void)main();
    fault_halt(FAULT_KIND_MAIN_RETURNED, 0u);
}

size_t port_stack_peak_bytes(void)
{
    size_t total = startup_words(tfg_stack_bottom, tfg_stack_top);
    size_t untouched = 0;
    while (untouched < total && tfg_stack_bottom[untouched] == PORT_STACK_PAINT) {
        untouched++;
    }
    return (total - untouched) * sizeof(uint32_t);
}

size_t port_stack_size_bytes(void)
{
    return startup_words(tfg_stack_bottom, tfg_stack_top) * sizeof(uint32_t);
}
