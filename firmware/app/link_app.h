// SPDX-License-Identifier: Apache-2.0
// The host link application: hal_link bytes <-> link_srv, wired to the grip
// application (commands, host watchdog, events) and to the bus and grip
// status (state telemetry). One static instance (no heap).
//
// Unit serial: the MCU's unique ID (hal_sys_unique_id). Reboot/bootloader:
// the grip is opened, the ack sent, then hal_sys_restart (see below).
#ifndef LINK_APP_H
#define LINK_APP_H

#include <stdint.h>

#include "link_srv.h"

#define LINK_APP_TX_RETRY_US 500u ///< retry a refused write after this long (us)
/// Restart no sooner than this after the request, so the ack has left the device (us).
#define LINK_APP_RESTART_MIN_US 20000u
/// Restart at the latest this long after the request, open or not (us).
#define LINK_APP_RESTART_MAX_US 2000000u

/// Start the link; control_period_us: the control loop period reported in hello (us).
void link_app_init(uint32_t now_us, uint32_t control_period_us);

/// Read host bytes, answer commands, queue telemetry, write what the link accepts.
void link_app_step(uint32_t now_us);

/// Earliest time link_app_step must run again (us): now when host bytes wait.
uint32_t link_app_next_wakeup_us(uint32_t now_us);

/// The server state, for diagnostics and tests.
const link_srv_t *link_app_srv(void);

#endif
