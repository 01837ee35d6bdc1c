// SPDX-License-Identifier: Apache-2.0
// Simulator side of the host port's tactile front end (hal_gpio + hal_adc):
// a model of the 74HC595 chain / column mux and pad enables that says which
// column of which pad is driven, and an ADC whose sequences take simulated
// time and read each sample from a source at its exact sample instant.
// Used by tfg_fw_tactile.c and lockstep.c only.
#ifndef HAL_HOST_TACT_H
#define HAL_HOST_TACT_H

#include <stdbool.h>
#include <stdint.h>

/// Analog source: ADC counts of pad's row mux channel mux_ch with column col driven, at t_ns.
typedef uint16_t (*host_adc_source_t)(uint8_t pad, uint8_t mux_ch, uint8_t col, uint64_t t_ns);

/// Forget pin states and the shift register; decode columns for col_drive (0 = 595, 1 = mux).
void host_gpio_reset(uint8_t col_drive, uint8_t cols);

/// The driven pad and column; false if no pad or not exactly one column is driven.
bool host_gpio_driven(uint8_t *pad, uint8_t *col);

/// Times both pads were enabled at once, or more than one column was latched on (count).
uint32_t host_gpio_glitches(void);

/// Idle ADC, conversion time conv_ns (ns) per sample, samples from source (NULL reads 0).
void host_adc_reset(uint32_t conv_ns, host_adc_source_t source);

/// Earliest future sample instant or sequence end after now_ns, or UINT64_MAX.
uint64_t host_adc_next_event_ns(uint64_t now_ns);

/// End of the running sequence (ns), or UINT64_MAX when none runs.
uint64_t host_adc_done_ns(void);

/// Latch every sample whose instant is at or before now_ns.
void host_adc_service(uint64_t now_ns);

/// Sequences started since reset (count).
uint32_t host_adc_sequences(void);

/// Main lockstep (lockstep.c), before fw_init: front-end models reset, the analog map to
/// TFG_FW_TACT_REST_COUNTS (pads at rest), records cleared.
void host_tact_main_reset(void);

/// Main lockstep, after fw_init: record every frame as the tactile lockstep does.
void host_tact_main_started(void);

#endif
