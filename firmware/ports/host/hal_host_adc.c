// SPDX-License-Identifier: Apache-2.0
// Host hal_adc: a sequence of n samples; sample i's mux address is set at
// t0 + i * (settle + conv), it is taken settle later and converted by
// t0 + (i + 1) * (settle + conv). Values come from the source at the sample
// instant, with the pad and column the GPIO model says are driven.
#include "hal_adc.h"

#include <stddef.h>
#include <stdint.h>

#include "hal_host_tact.h"
#include "sim_clock.h"

static host_adc_source_t g_source;
static uint32_t g_conv_ns = 1286u;
static bool g_running;
static bool g_done;
static uint8_t g_n;
static uint8_t g_next; // next sample to latch
static uint8_t g_addr[HAL_ADC_SEQ_MAX];
static uint16_t g_samples[HAL_ADC_SEQ_MAX];
static uint64_t g_t0_ns;
static uint64_t g_period_ns;
static uint64_t g_settle_ns;
static uint32_t g_sequences;

void host_adc_reset(uint32_t conv_ns, host_adc_source_t source)
{
    g_source = source;
    g_conv_ns = conv_ns;
    g_running = false;
    g_done = false;
    g_sequences = 0u;
}

void hal_adc_init(void)
{
}

uint32_t hal_adc_conversion_ns(void)
{
    return g_conv_ns;
}

bool hal_adc_seq_start(const uint8_t *mux_addr, uint8_t n, uint16_t settle_us)
{
    if (g_running || n == 0u || n > HAL_ADC_SEQ_MAX || mux_addr == NULL) {
        return false;
    }
    for (uint8_t i = 0; i < n; i++) {
        g_addr[i] = mux_addr[i];
    }
    g_n = n;
    g_next = 0u;
    g_t0_ns = sim_clock_now_ns();
    g_settle_ns = (uint64_t)settle_us * 1000u;
    g_period_ns = g_settle_ns + g_conv_ns;
    g_running = true;
    g_done = false;
    g_sequences++;
    return true;
}

static uint64_t sample_at_ns(uint8_t i)
{
    return g_t0_ns + (uint64_t)i * g_period_ns + g_settle_ns;
}

static uint64_t end_ns(void)
{
    return g_t0_ns + (uint64_t)g_n * g_period_ns;
}

uint64_t host_adc_next_event_ns(uint64_t now_ns)
{
    if (!g_running) {
        return UINT64_MAX;
    }
    if (g_next < g_n) {
        uint64_t t = sample_at_ns(g_next);
        return t > now_ns ? t : now_ns;
    }
    uint64_t t = end_ns();
    return t > now_ns ? t : now_ns;
}

uint64_t host_adc_done_ns(void)
{
    return g_running ? end_ns() : UINT64_MAX;
}

void host_adc_service(uint64_t now_ns)
{
    if (!g_running) {
        return;
    }
    while (g_next < g_n && sample_at_ns(g_next) <= now_ns) {
        uint8_t pad = 0u;
        uint8_t col = 0u;
        uint16_t v = 0u; // nothing driven: the row pull-down holds the input at 0 V
        if (g_source != NULL && host_gpio_driven(&pad, &col)) {
            v = g_source(pad, g_addr[g_next], col, sample_at_ns(g_next));
        }
        g_samples[g_next] = v > 4095u ? 4095u : v;
        g_next++;
    }
    if (g_next == g_n && end_ns() <= now_ns) {
        g_running = false;
        g_done = true;
    }
}

uint8_t hal_adc_seq_take(uint16_t *samples, uint8_t max, uint32_t *t_done_us)
{
    host_adc_service(sim_clock_now_ns());
    if (!g_done) {
        return 0u;
    }
    g_done = false;
    uint8_t n = g_n < max ? g_n : max;
    for (uint8_t i = 0; i < n; i++) {
        samples[i] = g_samples[i];
    }
    *t_done_us = (uint32_t)((end_ns() + 999u) / 1000u); // an MCU ISR can only see it later
    return n;
}

void hal_adc_seq_abort(void)
{
    g_running = false;
    g_done = false;
}

uint32_t host_adc_sequences(void)
{
    return g_sequences;
}
