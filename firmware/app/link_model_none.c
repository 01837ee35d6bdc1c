// SPDX-License-Identifier: Apache-2.0
// The image carries no on-board network: the handshake says model_hash 0.
#include "link_model.h"

uint32_t link_model_hash(void)
{
    return 0u;
}
