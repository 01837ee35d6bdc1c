# SPDX-License-Identifier: Apache-2.0
# Firmware image trailer check (length + CRC-32), run by the board at boot.
target_sources(tfg_core PRIVATE image_check.c)
