// SPDX-License-Identifier: Apache-2.0
// The visual_tokens command (RETAF): int8 wrist-camera tokens from the host, in
// chunks of up to LINK_CHUNK_BYTES, assembled per camera frame and handed to the
// force network app when the last chunk arrives. Only tokens_version 1 and the
// shipped model's token count and size are taken. One static instance (no heap).
#ifndef LINK_VISUAL_H
#define LINK_VISUAL_H

#include <stdint.h>

#include "link/link_msgs.h"
#include "tfg_err.h"

/// Take one decoded chunk at now_us. TFG_OK (stored, or the frame is now complete and
/// taken), TFG_ERR_NN_ARG (token count or size is not the model's, or the scale is not
/// its scale), TFG_ERR_LINK_FIELD_RANGE (unknown version, chunk index or count wrong for
/// the frame size), TFG_ERR_LINK_PAYLOAD_SHORT / _LONG (chunk length wrong).
tfg_err_t link_visual_on_chunk(const link_visual_tokens_t *m, uint32_t now_us);

/// Forget a partly received frame.
void link_visual_reset(void);

#endif
