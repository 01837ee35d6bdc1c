// SPDX-License-Identifier: Apache-2.0
// Host port's hal_link: a ring each way. A full TX ring refuses bytes, as a
// USB IN endpoint nobody reads would: the firmware's queue keeps them.
#include "hal_host_link.h"

#include "hal_link.h"
#include "tfg_fw_link.h"

typedef struct {
    uint8_t *buf;
    size_t cap;
    size_t head; // oldest byte
    size_t count;
} ring_t;

static uint8_t rx_mem[TFG_FW_LINK_RX_BYTES];
static uint8_t tx_mem[TFG_FW_LINK_TX_BYTES];
static ring_t rx_ring = {rx_mem, sizeof(rx_mem), 0u, 0u};
static ring_t tx_ring = {tx_mem, sizeof(tx_mem), 0u, 0u};
static bool attached;
static uint32_t tx_refused;
static uint32_t restart_kind;

static size_t ring_put(ring_t *r, const uint8_t *bytes, size_t n)
{
    size_t i = 0u;
    for (; i < n && r->count < r->cap; i++) {
        r->buf[(r->head + r->count) % r->cap] = bytes[i];
        r->count++;
    }
    return i;
}

static size_t ring_get(ring_t *r, uint8_t *out, size_t max)
{
    size_t i = 0u;
    for (; i < max && r->count > 0u; i++) {
        out[i] = r->buf[r->head];
        r->head = (r->head + 1u) % r->cap;
        r->count--;
    }
    return i;
}

void host_link_reset(bool attach)
{
    rx_ring.head = rx_ring.count = 0u;
    tx_ring.head = tx_ring.count = 0u;
    attached = attach;
    tx_refused = 0u;
    restart_kind = 0u;
}

void host_link_note_restart(uint32_t kind)
{
    restart_kind = kind;
}

uint32_t host_link_restart_request(void)
{
    return restart_kind;
}

size_t host_link_put(const uint8_t *bytes, size_t n)
{
    attached = true;
    return bytes ? ring_put(&rx_ring, bytes, n) : 0u;
}

size_t host_link_take(uint8_t *buf, size_t max)
{
    return buf ? ring_get(&tx_ring, buf, max) : 0u;
}

uint32_t host_link_tx_refused(void)
{
    return tx_refused;
}

size_t hal_link_write(const uint8_t *bytes, size_t n)
{
    if (!attached || bytes == NULL) {
        return 0u;
    }
    size_t got = ring_put(&tx_ring, bytes, n);
    tx_refused += (uint32_t)(n - got);
    return got;
}

size_t hal_link_read(uint8_t *buf, size_t max)
{
    return buf ? ring_get(&rx_ring, buf, max) : 0u;
}

size_t hal_link_rx_pending(void)
{
    return rx_ring.count;
}

bool hal_link_connected(void)
{
    return attached;
}

hal_link_kind_t hal_link_kind(void)
{
    return HAL_LINK_SIM;
}
