// SPDX-License-Identifier: Apache-2.0
// Host port hal_uart: a model of a single-wire half-duplex USART at a given
// baud rate, 10 bits per byte, in simulated time.
#include "hal_host_uart.h"

#include <string.h>

#include "hal_uart.h"
#include "sim_clock.h"

#define TX_CAP 2048u // bytes queued towards the simulator
#define RX_CAP 2048u // bytes queued towards the firmware

typedef struct {
    uint8_t byte;
    uint64_t t_ns;
} timed_byte_t;

static struct {
    uint32_t baud_bps;
    uint64_t line_free_ns; // when our last queued stop bit ends
    timed_byte_t tx[TX_CAP];
    size_t n_tx;
    timed_byte_t rx[RX_CAP]; // ring
    size_t rx_head, n_rx;
    uint32_t rx_overruns;
    uint32_t rx_collisions;
} uart;

static host_uart_tx_hook_t tx_hook;

void host_uart_set_tx_hook(host_uart_tx_hook_t hook)
{
    tx_hook = hook;
}

static uint64_t byte_time_ns(void)
{
    return (10ull * 1000000000ull + uart.baud_bps / 2u) / uart.baud_bps;
}

void host_uart_reset(void)
{
    memset(&uart, 0, sizeof uart);
    uart.baud_bps = 57600u;
}

void hal_uart_set_baud(uint32_t baud_bps)
{
    if (baud_bps == 0u) {
        return; // a zero rate would divide by zero; keep the last valid one
    }
    uart.baud_bps = baud_bps;
    uart.n_rx = 0u;
    uart.rx_head = 0u;
}

uint32_t hal_uart_baud(void)
{
    return uart.baud_bps;
}

// Bytes already on their way (a late reply) that would land while we now drive the line
// are lost too: the receiver is off for the whole of our request, not only when a reply
// is handed over.
static void host_uart_drop_rx_between(uint64_t t0_ns, uint64_t t1_ns)
{
    size_t keep = 0u;
    for (size_t i = 0u; i < uart.n_rx; i++) {
        timed_byte_t b = uart.rx[(uart.rx_head + i) % RX_CAP];
        if (b.t_ns > t0_ns && b.t_ns <= t1_ns) {
            uart.rx_collisions++;
            continue;
        }
        uart.rx[(uart.rx_head + keep) % RX_CAP] = b;
        keep++;
    }
    uart.n_rx = keep;
}

bool hal_uart_send(const uint8_t *bytes, size_t n)
{
    uint64_t now_ns = sim_clock_now_ns();
    if (hal_uart_tx_busy() || n > TX_CAP - uart.n_tx) {
        return false;
    }
    uint64_t t_ns = now_ns;
    for (size_t i = 0; i < n; i++) {
        t_ns += byte_time_ns();
        uart.tx[uart.n_tx++] = (timed_byte_t){.byte = bytes[i], .t_ns = t_ns};
    }
    uart.line_free_ns = t_ns;
    host_uart_drop_rx_between(now_ns, t_ns);
    if (tx_hook) {
        tx_hook();
    }
    return true;
}

bool hal_uart_tx_busy(void)
{
    return sim_clock_now_ns() < uart.line_free_ns;
}

size_t hal_uart_receive(uint8_t *buf, size_t max)
{
    uint64_t now_ns = sim_clock_now_ns();
    size_t n = 0;
    while (n < max && uart.n_rx > 0u && uart.rx[uart.rx_head].t_ns <= now_ns) {
        buf[n++] = uart.rx[uart.rx_head].byte;
        uart.rx_head = (uart.rx_head + 1u) % RX_CAP;
        uart.n_rx--;
    }
    return n;
}

uint32_t hal_uart_rx_overruns(void)
{
    return uart.rx_overruns;
}

size_t host_uart_take_tx(uint8_t *bytes, uint64_t *t_done_ns, size_t max)
{
    size_t n = uart.n_tx < max ? uart.n_tx : max;
    for (size_t i = 0; i < n; i++) {
        bytes[i] = uart.tx[i].byte;
        t_done_ns[i] = uart.tx[i].t_ns;
    }
    memmove(uart.tx, uart.tx + n, (uart.n_tx - n) * sizeof uart.tx[0]);
    uart.n_tx -= n;
    return n;
}

size_t host_uart_put_rx(const uint8_t *bytes, const uint64_t *t_done_ns, size_t n)
{
    size_t queued = 0;
    for (size_t i = 0; i < n; i++) {
        // The receiver is off while we drive the line (half duplex): a byte
        // that lands before our last stop bit is lost, as on the real wire.
        if (t_done_ns[i] <= uart.line_free_ns) {
            uart.rx_collisions++;
            continue;
        }
        if (uart.n_rx == RX_CAP) {
            uart.rx_overruns++;
            continue;
        }
        uart.rx[(uart.rx_head + uart.n_rx) % RX_CAP] =
            (timed_byte_t){.byte = bytes[i], .t_ns = t_done_ns[i]};
        uart.n_rx++;
        queued++;
    }
    return queued;
}

uint64_t host_uart_next_event_ns(uint64_t now_ns)
{
    uint64_t next = UINT64_MAX;
    if (uart.line_free_ns > now_ns) {
        next = uart.line_free_ns;
    }
    // Bytes already landed were offered at an earlier step; wake for the
    // first one still in flight (the ring is in arrival order).
    for (size_t i = 0; i < uart.n_rx; i++) {
        uint64_t t = uart.rx[(uart.rx_head + i) % RX_CAP].t_ns;
        if (t > now_ns) {
            if (t < next) {
                next = t;
            }
            break;
        }
    }
    return next;
}

uint32_t host_uart_rx_collisions(void)
{
    return uart.rx_collisions;
}
