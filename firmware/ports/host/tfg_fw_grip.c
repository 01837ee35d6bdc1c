// SPDX-License-Identifier: Apache-2.0
// The grip ABI: thin wrappers that stamp commands with the simulated time.
#include "tfg_fw_grip.h"

#include <stddef.h>

#include "hal_time.h"

uint32_t tfg_fw_grip_abi_version(void)
{
    return TFG_FW_GRIP_ABI_VERSION;
}

uint32_t tfg_fw_grip_sizeof(uint32_t which)
{
    switch (which) {
    case TFG_FW_GRIP_SIZE_STATUS:
        return (uint32_t)sizeof(grip_status_t);
    case TFG_FW_GRIP_SIZE_CFG:
        return (uint32_t)sizeof(grip_app_cfg_t);
    case TFG_FW_GRIP_SIZE_EVENT:
        return (uint32_t)sizeof(grasp_event_t);
    case TFG_FW_GRIP_SIZE_RECORD:
        return FORCE_CALIB_REC_BYTES;
    default:
        return 0u;
    }
}

int32_t tfg_fw_grip_grasp(int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                          int32_t width_hint_um)
{
    return grip_app_grasp(hal_time_us(), force_mN, ceiling_mN, speed_um_s, width_hint_um);
}

int32_t tfg_fw_grip_set_force(int32_t force_mN)
{
    return grip_app_set_force(hal_time_us(), force_mN);
}

int32_t tfg_fw_grip_release(int32_t width_um, int32_t speed_um_s)
{
    return grip_app_release(hal_time_us(), width_um, speed_um_s);
}

int32_t tfg_fw_grip_stop(void)
{
    return grip_app_stop(hal_time_us());
}

int32_t tfg_fw_grip_calib_drive(int16_t pwm_left, int16_t pwm_right)
{
    int16_t pwm[FORCE_N_FINGERS] = {pwm_left, pwm_right};
    return grip_app_calib_drive(hal_time_us(), pwm);
}

void tfg_fw_grip_host_alive(void)
{
    grip_app_host_alive(hal_time_us());
}

void tfg_fw_grip_tactile_contact(void)
{
    grip_app_tactile_contact();
}

void tfg_fw_grip_tactile_slip(void)
{
    grip_app_tactile_slip();
}

void tfg_fw_grip_status(grip_status_t *out)
{
    grip_app_status(out);
}

bool tfg_fw_grip_pop_event(grasp_event_t *out)
{
    return grip_app_pop_event(out);
}

void tfg_fw_grip_get_cfg(grip_app_cfg_t *out)
{
    grip_app_get_cfg(out);
}

int32_t tfg_fw_grip_set_cfg(const grip_app_cfg_t *cfg)
{
    return grip_app_set_cfg(cfg);
}

int32_t tfg_fw_grip_set_thermal_mode(uint8_t mode)
{
    return grip_app_set_thermal_mode(mode);
}

int32_t tfg_fw_grip_calib_put(const uint8_t *rec, uint32_t n)
{
    return grip_app_calib_put(rec, n);
}

uint32_t tfg_fw_grip_calib_get(uint8_t *out, uint32_t max)
{
    uint8_t rec[FORCE_CALIB_REC_BYTES];
    uint32_t n = grip_app_calib_get(rec);
    if (max < n) {
        return 0u;
    }
    for (uint32_t i = 0u; i < n; i++) {
        out[i] = rec[i];
    }
    return n;
}

uint32_t tfg_fw_grip_calib_default(uint8_t *out, uint32_t max)
{
    uint8_t rec[FORCE_CALIB_REC_BYTES];
    uint32_t n = force_calib_encode(force_calib_default(), rec);
    if (max < n) {
        return 0u;
    }
    for (uint32_t i = 0u; i < n; i++) {
        out[i] = rec[i];
    }
    return n;
}

int32_t tfg_fw_grip_calib_erase(void)
{
    return grip_app_calib_erase();
}

int32_t tfg_fw_grip_set_mode(uint8_t mode)
{
    return grip_app_set_mode(hal_time_us(), mode);
}

int32_t tfg_fw_grip_set_leader_spring(int32_t stiffness_mN_per_mm, int32_t preload_mN,
                                      int32_t rest_width_um, int32_t damping_mN_per_mm_s,
                                      int32_t push_max_mN)
{
    teleop_spring_t s = {
        .stiffness_mN_per_mm = stiffness_mN_per_mm,
        .preload_mN = preload_mN,
        .rest_width_um = rest_width_um,
        .damping_mN_per_mm_s = damping_mN_per_mm_s,
        .push_max_mN = push_max_mN,
    };
    return grip_app_set_leader_spring(&s);
}
