// SPDX-License-Identifier: Apache-2.0
// Private to bus_app*.c: the one static instance of the bus application and
// the functions its files share. Nothing outside app/bus_app*.c includes this.
#ifndef BUS_APP_INT_H
#define BUS_APP_INT_H

#include <stdbool.h>
#include <stdint.h>

#include "bus/dxl_alert.h"
#include "bus/dxl_bringup.h"
#include "bus/dxl_master.h"
#include "bus_app.h"
#include "tfg_limits.h"

#define BUS_APP_EVQ_LEN 32u               // events kept for the host (count)
#define BUS_APP_DROP_AFTER 3u             // failed cycles in a row before a servo leaves the cycle
#define BUS_APP_PROBE_SLOW_US 100000u     // PING period for a servo never configured (us)
#define BUS_APP_BRINGUP_RETRY_US 1000000u // wait before bring-up is tried again (us)
#define BUS_APP_ALERT_HOLDOFF_US 1000000u // no new recovery of a servo this soon after one (us)
#define BUS_APP_GUARD_US 20u              // slack kept before the next tick (us)
// A tripped Bus Watchdog makes the servo ignore Goal PWM without any error on
// the bus (SYNC_WRITE has no status), so the register is read this often.
#define BUS_APP_WDT_CHECK_US 50000u // (us)
#define BUS_APP_STARVE_TICKS 3u     // ticks a background request may wait for a gap (count)
// The supply changes slowly (a battery, a cable's drop under load); the force controller
// scales by it, so it is read in the gaps rather than in every cycle's feedback.
#define BUS_APP_SUPPLY_READ_US 100000u           // (us)
#define BUS_APP_PWM_MAX TFG_LIMIT_PWM_FULL_SCALE // Goal PWM magnitude for 100 % (raw)
#define BUS_APP_HW_UNKNOWN 0x100u // BUS_EV_ALERT value when Hardware Error Status was unreadable

/// Who the master is working for.
typedef enum {
    BUS_OWN_NONE = 0,
    BUS_OWN_BRINGUP = 1,
    BUS_OWN_CYC_WRITE = 2,
    BUS_OWN_CYC_READ = 3,
    BUS_OWN_BG = 4,
} bus_owner_t;

/// Phase of the application.
typedef enum {
    BUS_PH_BRINGUP = 0,
    BUS_PH_RUN = 1,
    BUS_PH_FAULT = 2,
} bus_phase_t;

/// Role of one servo in the cycle.
typedef enum {
    BUS_SRV_ACTIVE = 0,  // in SYNC_WRITE and SYNC_READ
    BUS_SRV_RECOVER = 1, // its alert machine (recovery or rejoin) runs in the gaps
    BUS_SRV_DROPPED = 2, // out of the cycle, PINGed until it answers
} bus_srv_mode_t;

/// Background request kinds.
typedef enum {
    BUS_BG_ALERT = 0,     // from the servo's alert machine
    BUS_BG_PROBE = 1,     // PING of a dropped servo
    BUS_BG_WDT = 2,       // re-arm a tripped Bus Watchdog (no reboot, torque stays on)
    BUS_BG_WDT_CHECK = 3, // READ Bus Watchdog: -1 means it tripped
    BUS_BG_SUPPLY = 4,    // READ Present Input Voltage
} bus_bg_kind_t;

/// Per-servo state.
typedef struct {
    uint8_t id;
    uint8_t mode;          // bus_srv_mode_t
    bool rejoin;           // the alert machine runs a rejoin, not an alert recovery
    bool faulted;          // FAULT reported, RESUMED not yet
    bool configured;       // has had our configuration at least once (RDT known)
    bool holdoff;          // holdoff_until_us is meaningful
    uint8_t fail_streak;   // failed cycles in a row
    uint8_t wdt_step;      // re-arming a tripped watchdog: 0 no, 1 write 0, 2 write cfg value
    uint32_t wdt_check_us; // next READ of the Bus Watchdog register
    uint32_t supply_us;    // next READ of Present Input Voltage
    uint16_t pwm_limit;    // PWM Limit read from the servo (raw)
    int16_t goal_pwm;      // requested Goal PWM (raw, not yet clamped)
    uint32_t lost_cycles;  // cycles without good feedback since the FAULT
    uint32_t probe_at_us;  // next PING while dropped
    uint32_t holdoff_until_us;
    bus_feedback_t fb;
} bus_srv_t;

/// The application.
typedef struct {
    bus_app_cfg_t cfg;
    uint8_t phase;    // bus_phase_t
    uint8_t owner;    // bus_owner_t
    uint8_t bg_servo; // servo of the background request in flight
    uint8_t bg_kind;  // bus_bg_kind_t of it
    bool bg_pending;  // bg_req polled, waiting for a gap
    uint8_t bg_pending_servo;
    uint8_t bg_pending_kind;
    uint8_t bg_wait_ticks; // ticks bg_req has waited
    uint8_t rr;            // round robin start for background work
    uint8_t cyc_n;         // servos in this cycle's SYNC_READ
    uint8_t cyc_ids[BUS_APP_N_SERVOS];
    uint32_t next_tick_us;
    uint32_t cycle_t0_us;
    uint32_t fault_retry_us;
    uint32_t now_us; // time of the last step
    bool kick;       // work is due before any event: step at once (after init)
    dxl_req_t bg_req;
    dxl_master_t m;
    dxl_bringup_t bu;
    dxl_alert_t al[BUS_APP_N_SERVOS];
    bus_srv_t srv[BUS_APP_N_SERVOS];
    bus_stats_t stats;
    bus_event_t evq[BUS_APP_EVQ_LEN];
    uint8_t ev_head;
    uint8_t ev_n;
} bus_app_t;

/// The one instance.
extern bus_app_t bus_app_g;

/// Wrap-safe "a is at or after b" (us).
static inline bool bus_after(uint32_t a_us, uint32_t b_us)
{
    return (int32_t)(a_us - b_us) >= 0;
}

/// Queue an event stamped now_us (drops the oldest when full).
void bus_app_event(uint32_t now_us, bus_event_type_t type, uint8_t id, uint16_t code,
                   uint32_t value);

/// Start a cycle at now_us (tick due, master free).
void bus_cycle_start(uint32_t now_us);

/// The SYNC_WRITE left: ask for the feedback.
void bus_cycle_read(uint32_t now_us);

/// The SYNC_READ (and its retries) finished with res.
void bus_cycle_done(const dxl_result_t *res, uint32_t now_us);

/// True if the status in r was lost, corrupted or refused at least once, retries included.
bool bus_reply_lost(const dxl_reply_t *r);

/// Give the gap before the next tick to recovery and probing; true if something started.
bool bus_bg_schedule(uint32_t now_us);

/// A background request finished with res.
void bus_bg_done(const dxl_result_t *res, uint32_t now_us);

/// A reply of servo i had the alert bit: start its recovery unless held off.
void bus_bg_alert_seen(uint8_t i, uint32_t now_us);

/// Earliest future timer of the background work (us); false if none.
bool bus_bg_wake_us(uint32_t now_us, uint32_t *t_us);

/// Run req on the master for owner (SET_BAUD at once); false if it could not start.
bool bus_app_exec(const dxl_req_t *req, bus_owner_t owner, uint32_t now_us);

#endif
