// SPDX-License-Identifier: Apache-2.0
#include "fault.h"

#include <stddef.h>

#include "debug_uart.h"
#include "isr.h"
#include "port_run.h"
#include "semihost.h"
#include "stm32f405_regs.h"
#include "text.h"

#define FAULT_BKPT_SEMIHOST 0xBEABu // Thumb encoding of `bkpt 0xAB`
#define SCB_DFSR_BKPT (1u << 1)
#define FAULT_FLASH_START 0x08000000u
#define FAULT_FLASH_END 0x08100000u

// Stacked exception frame, in the order the core pushes it.
enum { FRAME_R0 = 0, FRAME_R1, FRAME_R2, FRAME_R3, FRAME_R12, FRAME_LR, FRAME_PC, FRAME_XPSR };

__attribute__((section(".noinit"))) static fault_record_t g_fault;

static const char *fault_kind_name(uint32_t kind)
{
    switch (kind) {
    case FAULT_KIND_HARDFAULT:
        return "hardfault";
    case FAULT_KIND_UNEXPECTED_IRQ:
        return "unexpected-irq";
    case FAULT_KIND_MAIN_RETURNED:
        return "main-returned";
    case FAULT_KIND_IMAGE_BAD:
        return "image-bad";
    default:
        return "?";
    }
}

void fault_print(const char *prefix, const fault_record_t *rec)
{
    char line[200];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, prefix);
    text_str(&t, fault_kind_name(rec->kind));
    text_str(&t, " detail=");
    text_u32(&t, rec->detail);
    text_str(&t, " pc=");
    text_hex32(&t, rec->pc);
    text_str(&t, " lr=");
    text_hex32(&t, rec->lr);
    text_str(&t, " xpsr=");
    text_hex32(&t, rec->xpsr);
    text_str(&t, " cfsr=");
    text_hex32(&t, rec->cfsr);
    text_str(&t, " hfsr=");
    text_hex32(&t, rec->hfsr);
    text_str(&t, " mmfar=");
    text_hex32(&t, rec->mmfar);
    text_str(&t, " bfar=");
    text_hex32(&t, rec->bfar);
    text_str(&t, "\n");
    // Straight to the outputs: the fault path must not depend on hal_console's buffers.
    debug_uart_write(line);
    if (semihost_present()) {
        semihost_write0(line);
    }
}

bool fault_take_previous(fault_record_t *out)
{
    if (g_fault.magic != FAULT_MAGIC) {
        g_fault.count = 0u; // RAM came up random: start the count
        return false;
    }
    *out = g_fault;
    g_fault.magic = 0u;
    return true;
}

__attribute__((noreturn)) static void fault_safe_state(void)
{
    __asm volatile("cpsid i" ::: "memory");
    USART1->cr1 = 0u; // bus TX released; nothing more goes to the servos
    fault_print("FAULT ", &g_fault);
    port_run_on_fault();
    for (;;) {
        __asm volatile("wfi");
    }
}

static void fault_record(uint32_t kind, uint32_t detail, const uint32_t *frame)
{
    uint32_t count = (g_fault.magic == FAULT_MAGIC) ? g_fault.count : 0u;
    g_fault.kind = kind;
    g_fault.detail = detail;
    g_fault.pc = frame ? frame[FRAME_PC] : 0u;
    g_fault.lr = frame ? frame[FRAME_LR] : 0u;
    g_fault.xpsr = frame ? frame[FRAME_XPSR] : 0u;
    g_fault.cfsr = SCB_CFSR;
    g_fault.hfsr = SCB_HFSR;
    g_fault.mmfar = SCB_MMFAR;
    g_fault.bfar = SCB_BFAR;
    g_fault.count = count + 1u;
    g_fault.magic = FAULT_MAGIC;
}

void fault_halt(fault_kind_t kind, uint32_t detail)
{
    fault_record((uint32_t)kind, detail, NULL);
    fault_safe_state();
}

// A semihosting BKPT with no debugger attached lands here: skip it (returning
// -1 as the call's result) instead of treating it as a crash. Hardware flags
// it HFSR.DEBUGEVT; QEMU without -semihosting-config flags it FORCED. The
// instruction at the stacked PC is what decides; the PC is range-checked
// first so a wild PC cannot fault again in here.
static bool fault_skip_semihost_bkpt(uint32_t *frame)
{
    uint32_t pc = frame[FRAME_PC];
    uint32_t hfsr = SCB_HFSR & (SCB_HFSR_DEBUGEVT | SCB_HFSR_FORCED);
    if (hfsr == 0u || pc < FAULT_FLASH_START || pc >= FAULT_FLASH_END || (pc & 1u) != 0u) {
        return false;
    }
    if (*(const volatile uint16_t *)(uintptr_t)pc != FAULT_BKPT_SEMIHOST) {
        return false;
    }
    SCB_HFSR = hfsr; // write 1 to clear
    SCB_DFSR = SCB_DFSR_BKPT;
    frame[FRAME_R0] = 0xFFFFFFFFu;
    frame[FRAME_PC] = pc + 2u;
    semihost_mark_absent();
    return true;
}

void fault_hardfault_c(uint32_t *frame);
void fault_hardfault_c(uint32_t *frame)
{
    if (fault_skip_semihost_bkpt(frame)) {
        return;
    }
    fault_record(FAULT_KIND_HARDFAULT, 0u, frame);
    fault_safe_state();
}

// Entry: find the stacked frame (MSP or PSP, from EXC_RETURN bit 2) and hand
// it to C. Naked so that no prologue moves the stack before we read it.
__attribute__((naked)) void isr_hardfault(void)
{
    __asm volatile("tst lr, #4\n"
                   "ite eq\n"
                   "mrseq r0, msp\n"
                   "mrsne r0, psp\n"
                   "b fault_hardfault_c\n");
}
