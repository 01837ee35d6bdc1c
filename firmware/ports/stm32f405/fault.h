// SPDX-License-Identifier: Apache-2.0
// Fatal errors: HardFault (every configurable fault escalates to it), an
// unexpected interrupt, main() returning. The record lives in .noinit RAM so
// it survives the next reset and the board prints it at boot. The safe
// state is: interrupts off, the bus USART disabled (its open-drain TX pin is
// released, the line idles high and the servos' Bus Watchdog stops them),
// then the core waits for a debugger or a reset.
#ifndef FAULT_H
#define FAULT_H

#include <stdbool.h>
#include <stdint.h>

/// What stopped the firmware.
typedef enum {
    FAULT_KIND_NONE = 0,           ///< no fault recorded
    FAULT_KIND_HARDFAULT = 1,      ///< HardFault (see cfsr/hfsr)
    FAULT_KIND_UNEXPECTED_IRQ = 2, ///< an exception with no handler; detail = exception number
    FAULT_KIND_MAIN_RETURNED = 3,  ///< main() returned
    FAULT_KIND_IMAGE_BAD = 4,      ///< the flash image failed its CRC check; detail = status
} fault_kind_t;

/// Post-mortem record (registers as stacked by the core on exception entry).
typedef struct {
    uint32_t magic;  ///< FAULT_MAGIC when the record is valid
    uint32_t kind;   ///< fault_kind_t
    uint32_t detail; ///< kind-specific number
    uint32_t pc;     ///< faulting instruction address
    uint32_t lr;     ///< link register at the fault
    uint32_t xpsr;   ///< program status at the fault
    uint32_t cfsr;   ///< configurable fault status (MMFSR | BFSR << 8 | UFSR << 16)
    uint32_t hfsr;   ///< HardFault status
    uint32_t mmfar;  ///< MemManage fault address (if CFSR.MMARVALID)
    uint32_t bfar;   ///< BusFault address (if CFSR.BFARVALID)
    uint32_t count;  ///< faults recorded since power-up (count)
} fault_record_t;

/// Marks a valid fault record.
#define FAULT_MAGIC 0xFA017EC0u

/// Record kind/detail (no stacked frame), enter the safe state and halt; never returns.
__attribute__((noreturn)) void fault_halt(fault_kind_t kind, uint32_t detail);

/// If the previous run left a fault record, copy it to out, forget it and return true.
bool fault_take_previous(fault_record_t *out);

/// Print a fault record as one console line.
void fault_print(const char *prefix, const fault_record_t *rec);

#endif
