# SPDX-License-Identifier: Apache-2.0
tfg_add_test(test_image_check test_image_check.c)
