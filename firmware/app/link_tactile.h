// SPDX-License-Identifier: Apache-2.0
// The tactile commands and frames of the link server: tactile_baseline and
// tactile_request go to the ops (link_srv_ops_t.tactile_*; NULL: refused as
// not implemented), and full tactile frames leave as tactile_chunk telemetry,
// streamed every tactile_decimation scans (telemetry_config) and on request.
// Chunks never take the last free telemetry slot: state telemetry keeps its place.
#ifndef LINK_TACTILE_H
#define LINK_TACTILE_H

#include <stdint.h>

#include "link_srv.h"

/// Answer to a tactile_baseline or tactile_request command m (tfg_err_t for the ack).
tfg_err_t link_tactile_command(link_srv_t *s, const link_msg_t *m, uint32_t now_us);

/// Queue the tactile chunks that are due and fit (called from link_srv_poll).
void link_tactile_poll(link_srv_t *s, uint32_t now_us);

#endif
