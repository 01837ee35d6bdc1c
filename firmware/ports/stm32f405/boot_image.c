// SPDX-License-Identifier: Apache-2.0
#include "boot_image.h"

#include <stdint.h>

#include "fault.h"
#include "hal_console.h"
#include "image/image_check.h"
#include "text.h"

// The placeholder firmware/tools/image_stamp.py fills in after linking; the linker script
// puts its section last in flash, so the bytes before it are the whole image.
__attribute__((section(".image_trailer"), used)) static const uint32_t k_image_trailer[3] = {
    IMAGE_TRAILER_MAGIC, 0u, 0u};

extern const uint8_t tfg_flash_start[]; // linker script: the first byte of the image

static void boot_image_line(const char *verdict, const char *why, const image_report_t *r)
{
    char line[128];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, "image: ");
    text_u32(&t, r->length_B);
    text_str(&t, " bytes, crc32 ");
    text_hex32(&t, r->stored_crc);
    text_str(&t, " ");
    text_str(&t, verdict);
    text_str(&t, why);
    hal_console_line(line);
}

void boot_image_verify(void)
{
    uintptr_t start = (uintptr_t)tfg_flash_start;
    uintptr_t end = (uintptr_t)k_image_trailer + sizeof k_image_trailer;
    image_report_t r = image_check(tfg_flash_start, (size_t)(end - start));
    if (r.status == IMAGE_OK) {
        boot_image_line("ok", "", &r);
        return;
    }
    boot_image_line("FAULT: ", image_status_text(r.status), &r);
    fault_halt(FAULT_KIND_IMAGE_BAD, (uint32_t)r.status);
}
