// SPDX-License-Identifier: Apache-2.0
// The force adaptation application (RETAF, fast part): runs the int8 force network
// (models/force_net through nn_model.h) at a fixed rate on the latest processed
// tactile frame of both pads and its change over FORCE_NET_HISTORY_MS, the host's
// latest visual tokens and the grip's proprioception, and, while adaptation is
// enabled and the grasp is HOLDING or SLIP, hands the network's force to
// grip_app_adapt_force (clamped to the grasp ceiling and the 45 N hard ceiling,
// which grip_app enforces again). The link turns adaptation on with set_mode ADAPTIVE.
//
// Proprioception is (width_um, base force mN, closing speed um/s), the base force
// being the target the host (base policy) set last, not the one this app applied:
// the network was trained to correct the base command, not its own output.
//
// It never adapts when the visual tokens are older than token_stale_us, when the
// tactile frames stopped or a pad is unusable, or when the grip is frozen or has
// lost the host (grip_app_adapt_force refuses then too). One static instance (no heap).
#ifndef FORCE_NET_APP_H
#define FORCE_NET_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "grip_app.h"
#include "tactile/tact_proc.h"
#include "tfg_err.h"
#include "tfg_limits.h"

#define FORCE_NET_APP_PERIOD_MIN_US 2000u                       ///< fastest rate: 500 Hz (us)
#define FORCE_NET_APP_PERIOD_MAX_US 100000u                     ///< slowest rate: 10 Hz (us)
#define FORCE_NET_APP_HARD_CEILING_mN TFG_LIMIT_HARD_CEILING_mN ///< never asks for more (mN)
#define FORCE_NET_APP_FORCE_MIN_mN TFG_LIMIT_MIN_FORCE_mN ///< never asks for less: the floor (mN)
#define FORCE_NET_APP_HIST_SLOTS 5u ///< tactile snapshots kept for the change channels
#define FORCE_NET_APP_SNAP_US 5000u ///< snapshot spacing (us): history / (slots - 1)

/// Status flag bits (force_net_app_stats_t.flags).
enum {
    FORCE_NET_APP_FLAG_ENABLED = 1u << 0,      ///< adaptation enabled
    FORCE_NET_APP_FLAG_TOKENS_STALE = 1u << 1, ///< no visual tokens, or older than allowed
    FORCE_NET_APP_FLAG_NO_TACTILE = 1u << 2,   ///< tactile frames missing, stopped or unusable
    FORCE_NET_APP_FLAG_MODEL_BAD = 1u << 3,    ///< the model failed its boot check: never runs
    FORCE_NET_APP_FLAG_ADAPTING = 1u << 4,     ///< the last inference's force was applied
};

/// Configuration.
typedef struct {
    uint32_t period_us;        ///< inference period (us), FORCE_NET_APP_PERIOD_MIN/MAX_US
    uint32_t token_stale_us;   ///< visual tokens older than this stop adaptation (us)
    uint32_t tactile_stale_us; ///< a newest tactile frame older than this stops it (us)
} force_net_app_cfg_t;

/// What the app reads and drives, installed at init (fw_main passes the grip and tactile
/// apps; tests pass fakes). Keeps this module free of link-time dependencies on them.
typedef struct {
    void (*grip_status)(grip_status_t *out);    ///< grip_app_status
    tfg_err_t (*adapt_force)(int32_t force_mN); ///< grip_app_adapt_force
    const tact_proc_t *(*tactile)(void);        ///< tactile_app_proc
    bool (*pad_usable)(uint8_t pad);            ///< tactile_app_pad_usable
} force_net_app_io_t;

/// Counters and the last result, for telemetry and tests.
typedef struct {
    uint32_t inferences;      ///< network runs (count)
    uint32_t overruns;        ///< periods skipped because a step came late (count)
    uint32_t not_ready;       ///< periods without all inputs: no inference (count)
    uint32_t input_saturated; ///< input values clamped to int8 (count, all inputs)
    uint32_t layer_saturated; ///< layer outputs above int8 (count; below is ReLU, not counted)
    uint32_t applied;         ///< forces taken by grip_app_adapt_force (count)
    uint32_t clamped;         ///< outputs clamped to the floor or a ceiling (count)
    uint32_t tokens_accepted; ///< visual token sets taken (count)
    uint32_t tokens_refused;  ///< visual token sets refused (count)
    uint32_t errors;          ///< executor errors (count); the last in last_err
    uint16_t last_err;        ///< tfg_err_t of the last executor error
    uint16_t token_frame_id;  ///< camera frame of the tokens in use
    uint32_t token_t_us;      ///< their capture time (us)
    uint32_t last_t_us;       ///< time of the last inference (us)
    int32_t last_out_mN;      ///< network force of the last inference, unclamped (mN)
    int32_t last_applied_mN;  ///< last force handed to the grip (mN)
    int32_t base_mN;          ///< base force (host's target) fed as proprioception (mN)
    uint8_t flags;            ///< FORCE_NET_APP_FLAG_* bits
} force_net_app_stats_t;

/// Defaults: 100 Hz, tokens stale after 100 ms (3 camera frames), tactile after 20 ms.
force_net_app_cfg_t force_net_app_default_cfg(void);

/// Check the model (nn_model_verify) and start at now_us with io, adaptation disabled.
/// TFG_ERR_NN_ARG if cfg is out of range or io incomplete (nothing runs), or the model
/// check's error (MODEL_BAD: nothing runs).
tfg_err_t force_net_app_init(const force_net_app_cfg_t *cfg, const force_net_app_io_t *io,
                             uint32_t now_us);

/// Replace the configuration while running (checked as at init; the next inference is
/// due one new period after the last one). TFG_ERR_NN_ARG if out of range, nothing changes.
tfg_err_t force_net_app_set_cfg(const force_net_app_cfg_t *cfg);

/// Copy the configuration in use.
void force_net_app_get_cfg(force_net_app_cfg_t *out);

/// Snapshot tactile and run the network if due at now_us (never blocks).
void force_net_app_step(uint32_t now_us);

/// Earliest absolute time the app needs to run again (us).
uint32_t force_net_app_next_wakeup_us(void);

/// Enable (true) or disable adaptation; disabled, the network may run but never sets force.
/// Enabling is refused (stays disabled) with the boot check's error when the model failed
/// it or init never ran, TFG_ERR_LINK_UNSUPPORTED in a build without the network.
tfg_err_t force_net_app_enable(bool on);

/// Whether adaptation is enabled (set_mode ADAPTIVE).
bool force_net_app_enabled(void);

/// Take a set of visual tokens: n = FORCE_NET_VISUAL_TOKENS * FORCE_NET_TOKEN_DIM int8
/// values, token-major ([token][dim], the link's layout), quantized with scale (must be
/// the model's FORCE_NET_VISUAL_SCALE), captured at t_capture_us on the device clock.
/// TFG_ERR_NN_ARG (nothing changes) if the count or the scale does not match the model,
/// TFG_ERR_LINK_UNSUPPORTED in a build without the network.
tfg_err_t force_net_app_put_visual_tokens(const int8_t *tokens, uint32_t n, float scale,
                                          uint16_t frame_id, uint32_t t_capture_us,
                                          uint32_t now_us);

/// One inference on explicit inputs (what each step feeds it; public for the host's
/// cross-check with the Python integer reference): now and prev are both pads'
/// processed taxels (counts, pad-major, row-major, TACT_N_PADS x FORCE_NET_TACTILE_TAXELS)
/// FORCE_NET_HISTORY_MS apart, tokens token-major int8, proprio (width_um, base force mN,
/// closing speed um/s). *force_mN gets the network's force, unclamped. Counts into the
/// stats; TFG_ERR_NN_MODEL_HASH before a successful init, else the executor's error.
tfg_err_t force_net_app_infer(const int16_t *now, const int16_t *prev, const int8_t *tokens,
                              const int32_t proprio[3], int32_t *force_mN);

/// Visual tokens per camera frame the linked model reads (count); 0 without a model.
uint32_t force_net_app_token_count(void);

/// Values per visual token the linked model reads (count); 0 without a model.
uint32_t force_net_app_token_dim(void);

/// Copy the counters.
void force_net_app_stats(force_net_app_stats_t *out);

/// sizeof(force_net_app_stats_t) (bytes), for bindings that mirror it (hil_sim ctypes).
uint32_t force_net_app_stats_bytes(void);

#endif
