// SPDX-License-Identifier: Apache-2.0
// The image links the generated force network: report its recorded hash
// (read from the tables themselves, so the answer is whatever was linked).
#include "force_net_model.h"
#include "link_model.h"

_Static_assert(NN_MODEL_HASH_BYTES >= 4u, "model hash shorter than the handshake's word");

uint32_t link_model_hash(void)
{
    const uint8_t *h = g_force_net_model.hash;
    return (uint32_t)h[0] | ((uint32_t)h[1] << 8) | ((uint32_t)h[2] << 16) | ((uint32_t)h[3] << 24);
}
