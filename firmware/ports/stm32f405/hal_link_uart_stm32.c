// SPDX-License-Identifier: Apache-2.0
// hal_link over USART3 (TX PB10, RX PB11, AF7) for boards without native USB:
// the same COBS frames as on USB, 8N1 at HAL_LINK_UART_BPS. Interrupt driven
// both ways through two rings; nothing here waits on the peripheral, so a dead
// or absent UART leaves the link silent, never the firmware stuck. A UART has
// no "port open" signal: the link counts as connected once the host has sent
// a byte (telemetry before that would only fill the ring).
#include <stdbool.h>

#include "board_wake.h"
#include "clock.h"
#include "gpio.h"
#include "hal_link.h"
#include "isr.h"
#include "port_link.h"
#include "stm32f405_regs.h"
#include "uart_brr.h"

#define HAL_LINK_UART_BPS 1000000u // 1 Mbit/s: exact from the 42 MHz APB1 clock at 16x
#define LINK_USART ((usart_regs_t *)(uintptr_t)0x40004800u) // USART3
#define RCC_APB1ENR_USART3EN (1u << 18)
#define IRQ_USART3 39u
#define LINK_UART_IRQ_PRIO 6u
#define RX_RING 512u  // power of two (bytes)
#define TX_RING 1024u // power of two (bytes)

static uint8_t g_rx[RX_RING];
static uint8_t g_tx[TX_RING];
// Free-running indices: the ISR owns rx_head and tx_tail, thread code rx_tail and tx_head.
static volatile uint32_t g_rx_head, g_rx_tail, g_tx_head, g_tx_tail;
static volatile bool g_heard;
static bool g_up;

const char *port_link_init(void)
{
    RCC->apb1enr |= RCC_APB1ENR_USART3EN;
    (void)RCC->apb1enr;
    gpio_b_alternate(10u, GPIO_AF7_USART, false);
    gpio_b_alternate(11u, GPIO_AF7_USART, false);
    uart_brr_t b = uart_brr_compute(clock_info()->apb1_hz, HAL_LINK_UART_BPS);
    LINK_USART->cr1 = 0u;
    LINK_USART->cr2 = 0u;
    LINK_USART->cr3 = 0u;
    LINK_USART->brr = b.brr;
    LINK_USART->cr1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE |
                      (b.over8 ? USART_CR1_OVER8 : 0u);
    nvic_enable(IRQ_USART3, LINK_UART_IRQ_PRIO);
    g_up = true;
    return b.ok ? "link: UART USART3 PB10/PB11 8N1 1000000 bit/s"
                : "link: UART USART3 PB10/PB11 at an approximate rate (check the clock)";
}

void isr_usart3(void)
{
    uint32_t sr = LINK_USART->sr;
    if ((sr & (USART_SR_RXNE | USART_SR_ORE | USART_SR_FE | USART_SR_NF)) != 0u) {
        uint8_t byte = (uint8_t)LINK_USART->dr; // reading DR also clears ORE/FE/NF
        if ((sr & USART_SR_RXNE) != 0u && g_rx_head - g_rx_tail < RX_RING) {
            g_rx[g_rx_head % RX_RING] = byte; // full ring: dropped, the CRC catches the gap
            g_rx_head++;
            g_heard = true;
        }
        board_wake_signal();
    }
    if ((sr & USART_SR_TXE) != 0u && (LINK_USART->cr1 & USART_CR1_TXEIE) != 0u) {
        if (g_tx_tail != g_tx_head) {
            LINK_USART->dr = g_tx[g_tx_tail % TX_RING];
            g_tx_tail++;
        } else {
            LINK_USART->cr1 &= ~USART_CR1_TXEIE;
            board_wake_signal(); // room again for a blocked writer
        }
    }
}

size_t hal_link_write(const uint8_t *bytes, size_t n)
{
    if (!g_up) {
        return 0u;
    }
    size_t i = 0u;
    for (; i < n && g_tx_head - g_tx_tail < TX_RING; i++) {
        g_tx[g_tx_head % TX_RING] = bytes[i];
        g_tx_head++;
    }
    if (i > 0u) {
        uint32_t primask = irq_save();
        LINK_USART->cr1 |= USART_CR1_TXEIE;
        irq_restore(primask);
    }
    return i;
}

size_t hal_link_read(uint8_t *buf, size_t max)
{
    size_t i = 0u;
    for (; i < max && g_rx_tail != g_rx_head; i++) {
        buf[i] = g_rx[g_rx_tail % RX_RING];
        g_rx_tail++;
    }
    return i;
}

size_t hal_link_rx_pending(void)
{
    return (size_t)(g_rx_head - g_rx_tail);
}

bool hal_link_connected(void)
{
    return g_up && g_heard;
}

hal_link_kind_t hal_link_kind(void)
{
    return HAL_LINK_UART;
}
