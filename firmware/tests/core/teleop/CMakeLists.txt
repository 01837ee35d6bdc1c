# SPDX-License-Identifier: Apache-2.0
tfg_add_test(test_teleop_leader test_teleop_leader.c)
