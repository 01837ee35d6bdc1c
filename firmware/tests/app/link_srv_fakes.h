// SPDX-License-Identifier: Apache-2.0
// Shared scaffolding for the link server tests and its fuzz target, plain C (no CMocka, so
// the fuzzer can link it): a fake grip whose ops record their calls (lsf_ = link_srv_fakes),
// and the host side of the link (frame a command, feed it, decode what comes back).
#ifndef LINK_SRV_FAKES_H
#define LINK_SRV_FAKES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "link_srv.h"

/// What the fake grip reports and returns (set by a test), and what reached it (recorded).
typedef struct {
    uint8_t state;                        ///< grasp_state() (link_grasp_state_t)
    uint8_t mode;                         ///< mode in the state sample (link_mode_t)
    uint32_t faults;                      ///< fault_flags in the state sample (LINK_FAULT_* bits)
    int32_t ceiling_mN;                   ///< ceiling in the state sample (mN)
    tfg_err_t rc;                         ///< what grasp / set_force / release / stop return
    tfg_err_t calib_rc;                   ///< what calib_put returns; TFG_OK stores the record
    tfg_err_t baseline_rc;                ///< what tactile_baseline returns
    int events_left;                      ///< events pop_event still hands out (count)
    unsigned chunks_left;                 ///< tactile chunks tactile_chunk still hands out (count)
    int n_grasp;                          ///< grasp calls (count)
    int n_set_force;                      ///< set_force calls (count)
    int n_release;                        ///< release calls (count)
    int n_stop;                           ///< stop calls (count)
    int n_alive;                          ///< host_alive calls (count)
    int n_move;                           ///< move_to calls (count)
    int n_calib_put;                      ///< calib_put calls (count)
    int n_reboot;                         ///< reboot calls into the application (count)
    int n_boot;                           ///< reboot calls into the bootloader (count)
    int n_calib_drive;                    ///< calib_drive calls (count)
    int n_leader_spring;                  ///< set_leader_spring calls (count)
    link_set_leader_spring_t last_spring; ///< spring of the last set_leader_spring
    int32_t last_force;                   ///< force of the last grasp / set_force (mN)
    int32_t last_ceiling;                 ///< ceiling of the last grasp (mN)
    int32_t last_speed;                   ///< speed of the last grasp (um/s)
    int32_t last_hint;                    ///< width hint of the last grasp (um)
    int32_t last_width;                   ///< width of the last move_to (um)
    int32_t last_move_ceiling;            ///< ceiling of the last move_to (mN)
    int16_t last_pwm[2];                  ///< pwm of the last calib_drive (counts)
    int16_t last_thermal_mode;            ///< mode of the last set_thermal_mode; -1 = none yet
    uint8_t baseline_n;                   ///< n_frames of the last tactile_baseline (count)
    uint8_t requested;                    ///< n_frames of the last tactile_request (count)
    uint16_t decimation; ///< decimation of the last tactile_chunk; 0xFFFF = none yet
    uint8_t calib_store[LINK_SRV_CALIB_MAX_BYTES]; ///< the stored calibration record
    uint16_t calib_len;                            ///< its length (bytes)
    uint32_t calib_stored_id;                      ///< its identifier
} lsf_grip_t;

/// The fake grip's one instance.
extern lsf_grip_t lsf;

/// Every op but clear_faults (so faults clear themselves), all recording into lsf.
extern const link_srv_ops_t lsf_ops;

/// Only the mandatory ops: every optional command is refused.
extern const link_srv_ops_t lsf_basic_ops;

/// Back to an idle force-mode grip at the 45 N ceiling, nothing recorded, everything TFG_OK.
void lsf_reset(void);

/// Frame payload as a host frame with flags (LINK_FLAG_*) into out (LINK_FRAME_MAX_WIRE bytes);
/// returns its length (bytes), 0 if it does not encode.
size_t lsf_frame(uint8_t id, uint16_t seq, uint8_t flags, uint32_t t_us, const uint8_t *payload,
                 size_t n, uint8_t *out);

/// Encode m, frame it with seq (SYNC when 0) and feed it to s at now_us; true if all of it was
/// taken.
bool lsf_send_msg(link_srv_t *s, const link_msg_t *m, uint16_t seq, uint32_t now_us);

/// Called for every frame the host decodes, with the caller's ctx.
typedef void (*lsf_on_frame_t)(const link_frame_t *f, void *ctx);

/// Pull everything queued in s, piece bytes at a time, through dec; on_frame sees each frame.
/// Returns the frames decoded (count), or -1 if a byte broke the framing.
int lsf_drain(link_srv_t *s, link_decoder_t *dec, size_t piece, lsf_on_frame_t on_frame, void *ctx);

#endif
