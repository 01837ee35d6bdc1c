// SPDX-License-Identifier: Apache-2.0
// Which on-board network this build carries, for the handshake. Chosen at
// link time (CMake TFG_FORCE_NET): link_model_force_net.c reports the
// generated models/force_net tables linked into the image, link_model_none.c
// reports none.
#ifndef LINK_MODEL_H
#define LINK_MODEL_H

#include <stdint.h>

/// First 4 bytes of the linked model's hash as a little-endian word; 0 = no model linked.
uint32_t link_model_hash(void);

#endif
