// SPDX-License-Identifier: Apache-2.0
#include "fw_main.h"

#include "force_net_app.h"
#include "grip_app.h"
#include "hal_time.h"
#include "link_app.h"
#include "tactile_app.h"
#include "tactile_bridge.h"
#include "tactile_link.h"

// What the force network reads (grip status, tactile frames) and drives (the grip's target).
static const force_net_app_io_t k_force_net_io = {grip_app_status, grip_app_adapt_force,
                                                  tactile_app_proc, tactile_app_pad_usable};

void fw_init(const bus_app_cfg_t *bus_cfg, uint32_t now_us)
{
    bus_app_cfg_t cfg = bus_cfg ? *bus_cfg : bus_app_default_cfg();
    bus_app_init(&cfg, now_us);
    grip_app_init(now_us, cfg.cycle_period_us);
    tactile_app_cfg_t tact_cfg = tactile_app_default_cfg();
    // Refused (never with the defaults): nothing is scanned, no pad is usable, the grasp
    // runs on force alone.
    (void)tactile_app_init(&tact_cfg, now_us);
    tactile_bridge_init();
    tactile_link_init();
    // A model failing its boot check never runs (force_net_app_stats says why).
    force_net_app_cfg_t fn_cfg = force_net_app_default_cfg();
    (void)force_net_app_init(&fn_cfg, &k_force_net_io, now_us);
    link_app_init(now_us, cfg.cycle_period_us);
}

void fw_step(uint32_t now_us)
{
    bus_app_step(now_us);
    tactile_app_step(now_us);    // next scan line; a finished frame is processed at once
    tactile_bridge_step(now_us); // its onset/slip -> the grip's next tick; baseline freeze
    force_net_app_step(now_us);  // RETAF: network on the newest frame -> the grip's target
    grip_app_step(now_us); // right after the bus: a finished cycle's feedback -> next Goal PWM
    link_app_step(now_us); // after the grip: commands for the next tick, telemetry of this one
}

uint32_t fw_next_wakeup_us(void)
{
    // Each application added to fw_step adds its deadline here with hal_time_earliest().
    uint32_t t = hal_time_earliest(bus_app_next_wakeup_us(), grip_app_next_wakeup_us());
    t = hal_time_earliest(t, tactile_app_next_wakeup_us());
    t = hal_time_earliest(t, force_net_app_next_wakeup_us());
    return hal_time_earliest(t, link_app_next_wakeup_us(hal_time_us()));
}
