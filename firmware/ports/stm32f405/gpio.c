// SPDX-License-Identifier: Apache-2.0
#include "gpio.h"

#include "stm32f405_regs.h"

#define GPIO_B ((gpio_regs_t *)(uintptr_t)0x40020400u)
#define GPIO_RCC_GPIOBEN (1u << 1)

static void gpio_alternate(gpio_regs_t *port, uint32_t pin, uint32_t af, bool open_drain)
{
    uint32_t shift2 = 2u * pin;
    uint32_t shift4 = 4u * (pin & 7u);
    // AF number and output type before the mode, so the pin never drives with the wrong setting.
    port->afr[pin >> 3] = (port->afr[pin >> 3] & ~(0xFu << shift4)) | (af << shift4);
    port->otyper = (port->otyper & ~(1u << pin)) | ((open_drain ? 1u : 0u) << pin);
    port->ospeedr = (port->ospeedr & ~(3u << shift2)) | (GPIO_SPEED_VERY_HIGH << shift2);
    port->pupdr &= ~(3u << shift2);
    port->moder = (port->moder & ~(3u << shift2)) | (GPIO_MODE_AF << shift2);
}

void gpio_a_alternate(uint32_t pin, uint32_t af, bool open_drain)
{
    RCC->ahb1enr |= RCC_AHB1ENR_GPIOAEN;
    (void)RCC->ahb1enr; // the enable must land before the first GPIOA access
    gpio_alternate(GPIOA, pin, af, open_drain);
}

void gpio_b_alternate(uint32_t pin, uint32_t af, bool open_drain)
{
    RCC->ahb1enr |= GPIO_RCC_GPIOBEN;
    (void)RCC->ahb1enr;
    gpio_alternate(GPIO_B, pin, af, open_drain);
}
