// SPDX-License-Identifier: Apache-2.0
// The servo bus application: brings the two finger servos up (scan IDs and
// baud rates, configure), then runs the 1 kHz bus cycle (SYNC_WRITE Goal PWM,
// SYNC_READ feedback through indirect addresses), recovering from alerts.
// Driven by the port's main loop: call bus_app_step() whenever the port wakes
// (timer tick, UART byte, TX done) and sleep until bus_app_next_wakeup_us().
// One static instance: this module owns its state (no heap).
#ifndef BUS_APP_H
#define BUS_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "tfg_err.h"

#define BUS_APP_N_SERVOS 2u ///< finger servos on the bus (left, right)

/// Configuration fixed at init.
typedef struct {
    uint32_t run_baud_bps;         ///< bus rate after bring-up (bit/s), e.g. 2000000
    uint8_t ids[BUS_APP_N_SERVOS]; ///< servo IDs to use (left, right)
    uint8_t mirrored_index;   ///< which of ids[] drives the mirrored finger (Drive Mode reverse)
    uint16_t cycle_period_us; ///< bus cycle period (us), 1000 for 1 kHz
    uint8_t watchdog_20ms;    ///< Bus Watchdog value written to servos (units of 20 ms), 0 = off
    uint8_t max_retries;      ///< retries of a failed transaction within one cycle (count)
} bus_app_cfg_t;

/// Life cycle of the bus.
typedef enum {
    BUS_APP_BRINGUP = 0,    ///< scanning / configuring
    BUS_APP_RUNNING = 1,    ///< cyclic exchange
    BUS_APP_RECOVERING = 2, ///< alert recovery in progress for one servo (others keep running)
    BUS_APP_FAULT = 3,      ///< bring-up failed; retried periodically
} bus_app_state_t;

/// Latest feedback of one servo (raw Dynamixel units, decoded to signed ints).
typedef struct {
    bool valid;               ///< at least one good reply since bring-up
    uint32_t t_us;            ///< firmware time the reply completed (us)
    int16_t present_pwm;      ///< Present PWM (1/885 of full drive, signed)
    int16_t present_load;     ///< Present Load (0.1 %, signed, inferred by the servo)
    int32_t present_velocity; ///< Present Velocity (0.229 rpm units, signed)
    int32_t present_position; ///< Present Position (1/4096 rev)
    uint8_t present_temp_C;   ///< Present Temperature (degC, housing sensor)
    uint16_t supply_dV;       ///< Present Input Voltage (0.1 V)
    uint8_t hw_error_status;  ///< last Hardware Error Status read (bitfield, addr 70)
    uint32_t replies_lost;    ///< status packets of this servo lost or refused, retried ones too
                              ///< (count since init; never reset, so no loss goes unseen)
} bus_feedback_t;

/// Counters since init.
typedef struct {
    uint32_t cycles;        ///< cycles started (count)
    uint32_t cycles_ok;     ///< cycles with good feedback from every servo (count)
    uint32_t cycles_failed; ///< cycles that ended without good feedback from some servo (count)
    uint32_t overruns;   ///< cycle ticks skipped because the previous cycle was still busy (count)
    uint32_t retries;    ///< transaction retries (count)
    uint32_t rx_errors;  ///< rejected packets: CRC, length, stuffing, reserved, wrong ID (count)
    uint32_t timeouts;   ///< transactions that timed out (count)
    uint32_t alerts;     ///< alert recoveries started (count)
    uint32_t recoveries; ///< alert recoveries completed, torque back on (count)
    uint32_t last_cycle_us; ///< duration of the last completed cycle, tick to last reply (us)
    uint32_t max_cycle_us;  ///< longest completed cycle (us)
    uint32_t dev_errors;    ///< status packets whose ERR byte reported an error (count)
} bus_stats_t;

/// Kinds of event reported to the host.
typedef enum {
    BUS_EV_SERVO_FOUND = 1,    ///< value = baud found at (bit/s)
    BUS_EV_BRINGUP_DONE = 2,   ///< value = run baud (bit/s)
    BUS_EV_BRINGUP_FAILED = 3, ///< code = why
    BUS_EV_FAULT = 4,          ///< a cycle failed for this servo; code = tfg_err_t
    BUS_EV_ALERT = 5,          ///< alert bit seen; value = Hardware Error Status (bitfield)
    BUS_EV_RECOVERED = 6,      ///< alert recovery done; value = time it took (us)
    BUS_EV_RESUMED = 7,        ///< good feedback again after FAULT events; value = cycles lost
    BUS_EV_WATCHDOG = 8,       ///< servo's Bus Watchdog had tripped (goals ignored); re-armed
} bus_event_type_t;

/// One event, timestamped.
typedef struct {
    uint32_t t_us;  ///< firmware time (us)
    uint8_t type;   ///< bus_event_type_t
    uint8_t id;     ///< servo ID concerned (0xFF: whole bus)
    uint16_t code;  ///< tfg_err_t where relevant, else 0
    uint32_t value; ///< meaning depends on type (see bus_event_type_t)
} bus_event_t;

/// Start (or restart) the application with cfg; begins bring-up at now_us.
void bus_app_init(const bus_app_cfg_t *cfg, uint32_t now_us);

/// Run everything that is due at now_us (never blocks).
void bus_app_step(uint32_t now_us);

/// Earliest absolute time the app needs to run again if no byte arrives (us).
uint32_t bus_app_next_wakeup_us(void);

/// Set the Goal PWM sent every cycle (signed, +-885 = 100 %), clamped to the PWM Limit.
void bus_app_set_goal_pwm(const int16_t pwm[BUS_APP_N_SERVOS]);

/// Current state of the bus.
bus_app_state_t bus_app_state(void);

/// Copy the latest feedback of servo index i (0 = left); false if i is out of range.
bool bus_app_feedback(uint8_t i, bus_feedback_t *out);

/// Copy the counters.
void bus_app_stats(bus_stats_t *out);

/// Pop the oldest pending event; false if none. The queue keeps the newest when full.
bool bus_app_pop_event(bus_event_t *out);

/// Default configuration: IDs 1 and 2, 2 Mbps, 1 kHz, watchdog 100 ms, 2 retries.
bus_app_cfg_t bus_app_default_cfg(void);

#endif
