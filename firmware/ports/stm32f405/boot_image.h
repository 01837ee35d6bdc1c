// SPDX-License-Identifier: Apache-2.0
// The boot-time check of the flash image against the trailer the build wrote at its end
// (core/image/image_check.h). On a mismatch nothing else starts: the board prints the
// verdict and halts in the fault safe state, servos untouched.
#ifndef BOOT_IMAGE_H
#define BOOT_IMAGE_H

/// Check the image in flash, print one console line; halt (never return) on a mismatch.
void boot_image_verify(void);

#endif
