// SPDX-License-Identifier: Apache-2.0
// The device end of the host link, without hardware: bytes from the host go
// in (link_srv_rx), frame bytes for the host come out (link_srv_pull). It
// decodes commands, checks every field, calls the grip through an ops table
// and answers each command with exactly one reply; it turns control ticks
// into decimated state telemetry and grip events into event frames.
// Replies are never dropped: a command is only taken while the reply queue
// has room, so backpressure reaches the host as unread bytes. Telemetry is
// dropped and counted when its queue is full.
#ifndef LINK_SRV_H
#define LINK_SRV_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "link/link_frame.h"
#include "link/link_msgs.h"
#include "link/link_seq.h"
#include "link/link_txq.h"
#include "tfg_err.h"
#include "tfg_limits.h"

#define LINK_SRV_STATE_DECIMATION 10u ///< default: state every 10 control ticks (100 Hz at 1 kHz)
#define LINK_SRV_HARD_CEILING_mN TFG_LIMIT_HARD_CEILING_mN ///< no force above this is obeyed (mN)
#define LINK_SRV_FORCE_MIN_mN TFG_LIMIT_MIN_FORCE_mN ///< smallest force a grasp may ask for (mN)
#define LINK_SRV_CALIB_MAX_BYTES 320u ///< largest calibration blob staged or read (bytes)

/// What the server drives; every call gets the firmware time (us). Return tfg_err_t codes.
typedef struct {
    /// Close until contact, then hold force_mN; ceiling_mN 0 = the hard ceiling.
    tfg_err_t (*grasp)(uint32_t now_us, int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                       int32_t width_hint_um);
    /// New target force of the present grasp (mN).
    tfg_err_t (*set_force)(uint32_t now_us, int32_t force_mN);
    /// Release and open to width_um (0 = fully) at speed_um_s (0 = default).
    tfg_err_t (*release)(uint32_t now_us, int32_t width_um, int32_t speed_um_s);
    /// Stop moving: stop_mode is link_stop_mode_t (HOLD keeps the grip, never squeezing harder).
    tfg_err_t (*stop)(uint32_t now_us, uint8_t stop_mode);
    /// The host was heard (any accepted frame).
    void (*host_alive)(uint32_t now_us);
    /// Present link_grasp_state_t (set_mode is allowed only while IDLE).
    uint8_t (*grasp_state)(void);
    /// Fill a state sample (last_cmd_seq and tlm_dropped are filled by the server).
    void (*sample)(link_state_t *out);
    /// Pop the oldest event into *out; false if none (NULL: no events).
    bool (*pop_event)(link_event_t *out);
    /// Fill the identity fields of a hello reply (versions and hashes are the server's).
    void (*identify)(link_hello_reply_t *out);
    /// Position mode: move to width_um at speed_um_s, force limited by ceiling_mN (already
    /// checked against the hard ceiling). NULL: no position mode, move_to is refused.
    tfg_err_t (*move_to)(uint32_t now_us, int32_t width_um, int32_t speed_um_s, int32_t ceiling_mN);
    /// Switch to mode (link_mode_t; the server has checked the grip is IDLE). NULL: only FORCE.
    tfg_err_t (*set_mode)(uint32_t now_us, uint8_t mode);
    /// Encode the active calibration record into out; returns its length (bytes, at most
    /// LINK_SRV_CALIB_MAX_BYTES) and its identifier in *calib_id. NULL: calib_get refused.
    uint16_t (*calib_get)(uint8_t *out, uint32_t *calib_id);
    /// Check, store and activate a record of n bytes whose calib_id must be calib_id (the
    /// server has checked length and CRC-32). NULL: calib_commit refused.
    tfg_err_t (*calib_put)(uint32_t now_us, const uint8_t *rec, uint16_t n, uint32_t calib_id);
    /// Open the grip, then restart (bootloader: into the system bootloader) once the ack has
    /// gone. TFG_OK if it will happen; NULL or TFG_ERR_LINK_UNSUPPORTED: not on this build.
    tfg_err_t (*reboot)(uint32_t now_us, bool bootloader);
    /// Clear the faults in mask whose cause is gone; *still = those of mask still present
    /// (LINK_FAULT_* bits). NULL: faults clear themselves, only present ones are reported.
    tfg_err_t (*clear_faults)(uint32_t now_us, uint32_t mask, uint32_t *still);
    /// tactile_baseline: capture over n_frames scans. NULL: no pads, refused (link_tactile.h).
    tfg_err_t (*tactile_baseline)(uint32_t now_us, uint8_t n_frames);
    /// tactile_request: send the next n_frames full frames. NULL: no pads, refused.
    tfg_err_t (*tactile_request)(uint32_t now_us, uint8_t n_frames);
    /// Next tactile_chunk to send, streaming every decimation-th scan (0: requested ones only);
    /// false if none. NULL: no tactile frames.
    bool (*tactile_chunk)(uint16_t decimation, link_tactile_chunk_t *out);
    /// calib_drive: raw PWM per finger (counts, schema-checked); refused outside IDLE /
    /// calibrating in force mode. NULL: no calibration drive, refused.
    tfg_err_t (*calib_drive)(uint32_t now_us, const int16_t pwm[2]);
    /// set_thermal_mode: link_thermal_mode_t. NULL: fixed compensation, refused.
    tfg_err_t (*set_thermal_mode)(uint32_t now_us, uint8_t mode);
    /// set_leader_spring: the leader's spring (schema-checked; the grip clamps it again,
    /// TFG_ERR_LIMIT_FORCE when it did). NULL: no teleoperation leader, refused.
    tfg_err_t (*set_leader_spring)(uint32_t now_us, const link_set_leader_spring_t *spring);
} link_srv_ops_t;

/// Counters since init.
typedef struct {
    uint32_t commands;    ///< commands executed (count)
    uint32_t refused;     ///< commands answered with an error, not executed (count)
    uint32_t dup;         ///< duplicate commands answered again, not executed (count)
    uint32_t rx_held;     ///< times reading stopped because the reply queue was full (count)
    uint32_t tlm_offered; ///< telemetry messages produced (count)
} link_srv_stats_t;

/// Server state (one per link; static storage).
typedef struct {
    const link_srv_ops_t *ops;               ///< what it drives
    link_decoder_t dec;                      ///< frames from the host
    link_seq_t seq;                          ///< their sequence numbers
    link_txq_t txq;                          ///< frames to the host
    uint16_t state_decimation;               ///< state every N ticks; 0 = off
    uint16_t tactile_decimation;             ///< full tactile frame every N scans; 0 = off
    uint16_t status_period_ms;               ///< link_status period; 0 = off (ms)
    uint32_t next_status_us;                 ///< when the next link_status is due (us)
    bool ticked;                             ///< a tick has been seen since init
    uint32_t last_tick;                      ///< control tick count of the last call (count)
    uint16_t last_cmd_seq;                   ///< sequence number of the last command executed
    bool have_reply;                         ///< reply_* holds the answer to the newest command
    uint16_t reply_seq;                      ///< sequence number of that command
    uint8_t reply_id;                        ///< its reply message ID
    uint16_t reply_n;                        ///< its reply payload length (bytes)
    uint8_t reply[LINK_MAX_PAYLOAD];         ///< its reply payload
    link_srv_stats_t st;                     ///< counters
    uint16_t stage_total;                    ///< calib_put: announced blob length (bytes); 0 = none
    uint16_t stage_n;                        ///< calib_put: bytes staged so far, in order (bytes)
    uint8_t stage[LINK_SRV_CALIB_MAX_BYTES]; ///< calib_put staging area
    uint8_t calib_rd[LINK_SRV_CALIB_MAX_BYTES]; ///< calib_get: the record being read
} link_srv_t;

/// Start with nothing queued, default telemetry rates.
void link_srv_init(link_srv_t *s, const link_srv_ops_t *ops);

/// Feed n bytes from the host at now_us; returns how many were consumed (bytes). Fewer than n
/// only when the reply queue is full: offer the rest again after pulling.
size_t link_srv_rx(link_srv_t *s, const uint8_t *bytes, size_t n, uint32_t now_us);

/// The control loop has run `ticks` ticks in total (count) at now_us: queue state telemetry at
/// the decimated rate, events and the periodic link_status.
void link_srv_poll(link_srv_t *s, uint32_t ticks, uint32_t now_us);

/// Copy up to cap bytes of frames for the host into dst; returns the count (bytes).
size_t link_srv_pull(link_srv_t *s, uint8_t *dst, size_t cap);

/// True when frames are waiting to be pulled.
bool link_srv_tx_pending(const link_srv_t *s);

/// Earliest time the periodic link_status is due (us); now_us + 1 s if off.
uint32_t link_srv_next_due_us(const link_srv_t *s, uint32_t now_us);

#endif
