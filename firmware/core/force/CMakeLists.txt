# SPDX-License-Identifier: Apache-2.0
# Force control: calibration table and its record, winding temperature, controller.
target_sources(tfg_core PRIVATE
  force_calib.c
  force_calib_rec.c
  force_calib_default.c
  force_thermal.c
  force_ctrl.c
  force_ctrl_modes.c
  force_ctrl_boost.c
  pos_ctrl.c)
