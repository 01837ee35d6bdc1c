// SPDX-License-Identifier: Apache-2.0
// C ABI of the grip application in libtfg_fw (hil_sim/src/hil_sim/grip_lockstep.py
// mirrors it with ctypes): grasp commands, status, events, configuration,
// calibration records, and the host port's RAM-backed non-volatile storage.
// Commands are stamped with the simulated time (hal_time_us()). Structures
// are the firmware's own (grip_app.h, grasp_sm.h); tfg_fw_grip_sizeof lets
// the binding check its mirrors. Bump TFG_FW_GRIP_ABI_VERSION on any change.
#ifndef TFG_FW_GRIP_H
#define TFG_FW_GRIP_H

#include <stdbool.h>
#include <stdint.h>

#include "grip_app.h"

#define TFG_FW_GRIP_ABI_VERSION 2u ///< version of this C ABI (integer)
#define TFG_FW_NVM_BYTES 1024u     ///< size of the host port's storage area (bytes)

/// Structures whose size tfg_fw_grip_sizeof reports.
typedef enum {
    TFG_FW_GRIP_SIZE_STATUS = 0, ///< grip_status_t
    TFG_FW_GRIP_SIZE_CFG = 1,    ///< grip_app_cfg_t
    TFG_FW_GRIP_SIZE_EVENT = 2,  ///< grasp_event_t
    TFG_FW_GRIP_SIZE_RECORD = 3, ///< encoded calibration record (bytes)
} tfg_fw_grip_size_t;

/// ABI version of the loaded library (compare with TFG_FW_GRIP_ABI_VERSION).
uint32_t tfg_fw_grip_abi_version(void);

/// sizeof of a structure of this ABI (bytes), 0 for an unknown one.
uint32_t tfg_fw_grip_sizeof(uint32_t which);

/// grasp(force, ceiling, speed, width hint): mN, mN (0: 45 N), um/s (0: default), um (0: none).
int32_t tfg_fw_grip_grasp(int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                          int32_t width_hint_um);

/// New target force (mN).
int32_t tfg_fw_grip_set_force(int32_t force_mN);

/// Release, then open to width_um (0: fully) at speed_um_s (0: default).
int32_t tfg_fw_grip_release(int32_t width_um, int32_t speed_um_s);

/// Stop all drive.
int32_t tfg_fw_grip_stop(void);

/// Calibration drive, PWM per finger (counts).
int32_t tfg_fw_grip_calib_drive(int16_t pwm_left, int16_t pwm_right);

/// The host is alive (what every valid host frame will do).
void tfg_fw_grip_host_alive(void);

/// Tactile onset (contact) seen; used at the next control tick.
void tfg_fw_grip_tactile_contact(void);

/// Tactile slip seen; used at the next control tick.
void tfg_fw_grip_tactile_slip(void);

/// Copy the status.
void tfg_fw_grip_status(grip_status_t *out);

/// Pop the oldest grasp event; false if none.
bool tfg_fw_grip_pop_event(grasp_event_t *out);

/// Copy the configuration in use.
void tfg_fw_grip_get_cfg(grip_app_cfg_t *out);

/// Replace the configuration (only while IDLE).
int32_t tfg_fw_grip_set_cfg(const grip_app_cfg_t *cfg);

/// Thermal compensation mode: 0 none, 1 sensor, 2 model.
int32_t tfg_fw_grip_set_thermal_mode(uint8_t mode);

/// Switch mode (grip_mode_t: 0 force, 1 position, 2 teleop leader); only while IDLE.
int32_t tfg_fw_grip_set_mode(uint8_t mode);

/// Leader spring: stiffness (mN/mm), preload (mN), rest width (um), damping (mN per mm/s),
/// most push (mN); clamped by the firmware (TFG_ERR_LIMIT_FORCE if anything was).
int32_t tfg_fw_grip_set_leader_spring(int32_t stiffness_mN_per_mm, int32_t preload_mN,
                                      int32_t rest_width_um, int32_t damping_mN_per_mm_s,
                                      int32_t push_max_mN);

/// Check, store and activate an encoded calibration record of n bytes.
int32_t tfg_fw_grip_calib_put(const uint8_t *rec, uint32_t n);

/// Encoded active calibration into out (max bytes); returns bytes written (0 if max too small).
uint32_t tfg_fw_grip_calib_get(uint8_t *out, uint32_t max);

/// Encoded datasheet default calibration into out; returns bytes written (0 if max too small).
uint32_t tfg_fw_grip_calib_default(uint8_t *out, uint32_t max);

/// Erase the stored calibration; the default becomes active.
int32_t tfg_fw_grip_calib_erase(void);

/// Copy up to max bytes of the storage area into out; returns bytes copied.
uint32_t tfg_fw_nvm_get(uint8_t *out, uint32_t max);

/// Overwrite the storage area with n bytes (rest erased), as if flashed; returns bytes stored.
uint32_t tfg_fw_nvm_put(const uint8_t *data, uint32_t n);

/// Make the next n_ops erase/program operations fail (fault injection).
void tfg_fw_nvm_fail_next(uint32_t n_ops);

#endif
