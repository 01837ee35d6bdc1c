// SPDX-License-Identifier: Apache-2.0
// Inside the link server: the reply helpers of link_srv.c and the handlers
// kept in link_srv_cmd.c (position, calibration transfer, reboot, faults), so
// each file stays small. Not for use outside link_srv*.c.
#ifndef LINK_SRV_INT_H
#define LINK_SRV_INT_H

#include "link_srv.h"

/// Queue m as the reply to command cmd_seq, kept for a retransmitted command.
void link_srv_reply(link_srv_t *s, const link_msg_t *m, uint16_t cmd_seq, uint32_t now_us);

/// Answer command (id, seq) with err and detail; counted as refused, not executed.
void link_srv_refuse(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t err, int32_t detail,
                     uint32_t now_us);

/// Answer command (id, seq) with the grip's rc: OK (or a clamp) counts as executed. An OK
/// with a non-zero detail (bytes staged, ...) sends that detail instead of the clamp code.
void link_srv_done(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t rc, int32_t detail,
                   uint32_t now_us);

/// move_to: ceiling checked here; refused with TFG_ERR_GRASP_MODE outside POSITION mode.
void link_srv_on_move_to(link_srv_t *s, const link_move_to_t *m, uint16_t seq, uint32_t now_us);

/// calib_get: one calib_chunk of the active record from offset (bytes).
void link_srv_on_calib_get(link_srv_t *s, uint16_t offset, uint16_t seq, uint32_t now_us);

/// calib_put: stage one chunk (in order from offset 0, which restarts the staging).
void link_srv_on_calib_put(link_srv_t *s, const link_calib_put_t *m, uint16_t seq, uint32_t now_us);

/// calib_commit: check length and CRC-32 of the staged blob, then hand it to the grip.
void link_srv_on_calib_commit(link_srv_t *s, const link_calib_commit_t *m, uint16_t seq,
                              uint32_t now_us);

/// reboot / bootloader (id says which; magic already checked by the decoder).
void link_srv_on_reboot(link_srv_t *s, uint8_t id, uint16_t seq, uint32_t now_us);

/// clear_faults: OK if none of mask is still present, else TFG_ERR_GRIP_FAULT_ACTIVE.
void link_srv_on_clear_faults(link_srv_t *s, uint32_t mask, uint16_t seq, uint32_t now_us);

/// calib_drive / set_thermal_mode / set_leader_spring: handed to their ops (refused as unsupported
/// without one).
void link_srv_on_calib_cmd(link_srv_t *s, const link_msg_t *m, uint16_t seq, uint32_t now_us);

#endif
