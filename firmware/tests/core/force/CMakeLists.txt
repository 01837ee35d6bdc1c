# SPDX-License-Identifier: Apache-2.0
tfg_add_test(test_force_calib test_force_calib.c)
tfg_add_test(test_force_calib_rec test_force_calib_rec.c)
tfg_add_test(test_force_thermal test_force_thermal.c LIBS m)
tfg_add_test(test_force_ctrl test_force_ctrl.c)
tfg_add_test(test_force_boost test_force_boost.c)
tfg_add_test(test_pos_ctrl test_pos_ctrl.c)
