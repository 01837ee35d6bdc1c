// SPDX-License-Identifier: Apache-2.0
// Pin muxing helpers: GPIOA (servo bus, console, USB) and GPIOB (UART link fallback).
#ifndef GPIO_H
#define GPIO_H

#include <stdbool.h>
#include <stdint.h>

/// Put GPIOA pin (0..15) on alternate function af, very high speed, open drain or push-pull, no
/// pull resistor.
void gpio_a_alternate(uint32_t pin, uint32_t af, bool open_drain);

/// The same for a GPIOB pin (0..15).
void gpio_b_alternate(uint32_t pin, uint32_t af, bool open_drain);

#endif
