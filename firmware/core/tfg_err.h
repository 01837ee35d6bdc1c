// SPDX-License-Identifier: Apache-2.0
// One error enum for the whole firmware. Numbers are stable: the same value
// travels to the host in telemetry and events, so never renumber, only append.
#ifndef TFG_ERR_H
#define TFG_ERR_H

/// Result/error code shared by every firmware module and the host (unitless).
typedef enum {
    TFG_OK = 0,

    /* 100-199: transport (Dynamixel wire and framing) */
    TFG_ERR_DXL_TIMEOUT = 100,     ///< no (complete) status packet before the deadline
    TFG_ERR_DXL_CRC = 101,         ///< CRC-16 of a received packet did not match
    TFG_ERR_DXL_LENGTH = 102,      ///< LEN field impossible (too short, too long for our buffer)
    TFG_ERR_DXL_RESERVED = 103,    ///< reserved byte after the header was not 0x00
    TFG_ERR_DXL_WRONG_ID = 104,    ///< well-formed packet from an ID we did not address
    TFG_ERR_DXL_BAD_INST = 105,    ///< status expected but another instruction arrived
    TFG_ERR_DXL_STUFFING = 106,    ///< byte stuffing inconsistent (FF FF FD not followed by FD)
    TFG_ERR_DXL_BUSY = 107,        ///< a transaction is already in flight
    TFG_ERR_DXL_ARG = 108,         ///< request does not fit in a packet / bad arguments
    TFG_ERR_DXL_SHORT_REPLY = 109, ///< status packet carried fewer data bytes than asked for
    TFG_ERR_DXL_NO_SERVO = 110,    ///< bring-up found no servo at any ID / baud rate tried

    /* 120-139: host link (COBS framing, message codec, transmit queue); see firmware/link */
    TFG_ERR_LINK_COBS = 120,          ///< COBS blocks broken: truncated block or empty tail
    TFG_ERR_LINK_CRC = 121,           ///< CRC-32 of a received frame did not match
    TFG_ERR_LINK_TOO_LONG = 122,      ///< frame longer than the decoder buffer before its delimiter
    TFG_ERR_LINK_TOO_SHORT = 123,     ///< frame shorter than header + CRC
    TFG_ERR_LINK_VERSION = 124,       ///< frame of another protocol version
    TFG_ERR_LINK_UNKNOWN_MSG = 125,   ///< message ID unknown, or not sent in this direction
    TFG_ERR_LINK_PAYLOAD_SHORT = 126, ///< payload shorter than the message's fixed fields
    TFG_ERR_LINK_PAYLOAD_LONG = 127,  ///< payload longer than allowed, or a partial array element
    TFG_ERR_LINK_FIELD_RANGE = 128,   ///< a field outside its schema range, enum or bool values
    TFG_ERR_LINK_TXQ_FULL = 129,      ///< transmit queue full: telemetry dropped, reply refused
    TFG_ERR_LINK_ARG = 130,           ///< output buffer too small or bad arguments
    TFG_ERR_LINK_DUPLICATE = 131,     ///< sequence number already seen: not executed again
    TFG_ERR_LINK_STALE = 132,         ///< sequence number older than the duplicate window
    TFG_ERR_LINK_UNSUPPORTED = 133,   ///< command not offered by this build (e.g. no bootloader)

    /* 200-219: device status, from the ERR byte of a status packet (bits 6..0 + 200) */
    TFG_ERR_DEV_RESULT_FAIL = 201, ///< servo could not process the instruction
    TFG_ERR_DEV_INSTRUCTION = 202, ///< undefined instruction, or ACTION without REG_WRITE
    TFG_ERR_DEV_CRC = 203,         ///< servo saw a CRC error in our packet
    TFG_ERR_DEV_DATA_RANGE = 204,  ///< value outside the register's range
    TFG_ERR_DEV_DATA_LENGTH = 205, ///< data shorter than the register
    TFG_ERR_DEV_DATA_LIMIT = 206,  ///< value beyond a limit register
    TFG_ERR_DEV_ACCESS = 207,      ///< read-only register, or EEPROM write with torque on
    TFG_ERR_DEV_ALERT = 210,       ///< alert bit set: read Hardware Error Status (addr 70)

    /* 220-239: gripper faults found by the control application */
    TFG_ERR_GRIP_FEEDBACK = 220,     ///< servo feedback missing or stale (bus fault, servo lost)
    TFG_ERR_GRIP_HOST_TIMEOUT = 221, ///< host not heard within its watchdog timeout
    TFG_ERR_GRIP_FAULT_ACTIVE = 222, ///< clear_faults refused: the fault's cause is still present

    /* 300-399: a limit is active (the command was clamped or refused) */
    TFG_ERR_LIMIT_FORCE = 300,       ///< force request above the active ceiling
    TFG_ERR_LIMIT_FORCE_FLOOR = 301, ///< force request below the smallest commandable force
    TFG_ERR_LIMIT_WIDTH = 302,       ///< width request outside the soft jaw limits
    TFG_ERR_LIMIT_SPEED = 303,       ///< speed request outside the allowed range
    TFG_ERR_LIMIT_PWM = 304,         ///< a PWM reached the hard cap (45 N PWM or absolute cap)

    /* 400-449: on-board network (model tables, int8 kernels) */
    TFG_ERR_NN_ARG = 400,        ///< layer parameters or shapes outside what the kernels support
    TFG_ERR_NN_ARENA = 401,      ///< a tensor lies outside the arena, or overlaps one it must not
    TFG_ERR_NN_SCHEMA = 402,     ///< model tables generated for another schema version
    TFG_ERR_NN_MODEL_HASH = 403, ///< model data does not match the hash recorded with it

    /* 450-469: tactile sensing faults (pad and line travel in the event) */
    TFG_ERR_TACT_DEAD_ROW = 450,         ///< a row reads below the rest floor: open line
    TFG_ERR_TACT_DEAD_COL = 451,         ///< a column reads below the rest floor: open line
    TFG_ERR_TACT_SHORTED_COL = 452,      ///< a column reads saturated on most rows (shorted line)
    TFG_ERR_TACT_PAD_DISCONNECTED = 453, ///< every row of a pad is dead (connector off)
    TFG_ERR_TACT_SATURATED = 454,        ///< taxels stuck at the top of the ADC range
    TFG_ERR_TACT_SCAN_TIMEOUT = 455,     ///< an ADC burst never completed
    TFG_ERR_TACT_BASELINE_FROZEN = 456,  ///< baseline capture refused: frozen during a grasp
    TFG_ERR_TACT_NOT_AT_REST = 457,      ///< baseline capture refused: a pad is in contact
    TFG_ERR_TACT_CFG = 458,              ///< tactile configuration out of range

    /* 500-519: calibration data and its storage */
    TFG_ERR_CAL_VERSION = 500,      ///< calibration record of another schema version
    TFG_ERR_CAL_UNIT = 501,         ///< calibration made for another unit
    TFG_ERR_CAL_NOT_MONOTONE = 502, ///< force or PWM points not strictly increasing
    TFG_ERR_CAL_RANGE = 503,        ///< a calibration field outside its allowed range
    TFG_ERR_CAL_CORRUPT = 504,      ///< stored record damaged (magic, length or CRC)
    TFG_ERR_CAL_MISSING = 505,      ///< no calibration record stored
    TFG_ERR_NVM_IO = 506,           ///< non-volatile storage read, erase or program failed
    TFG_ERR_CAL_STAGE_LENGTH = 507, ///< staged blob: chunk out of order, gaps, or wrong length
    TFG_ERR_CAL_STAGE_CRC = 508,    ///< staged blob: CRC-32 differs from the one committed
    TFG_ERR_CAL_STAGE_ID = 509,     ///< staged blob: calib_id differs from the one committed

    /* 520-539: grasp commands */
    TFG_ERR_GRASP_STATE = 520,     ///< command not allowed in the present grasp state
    TFG_ERR_GRASP_NOT_READY = 521, ///< servos not running (bring-up, fault)
    TFG_ERR_GRASP_ARG = 522,       ///< command argument invalid
    TFG_ERR_GRASP_MODE = 523,      ///< command belongs to another control mode (move_to in FORCE)
    TFG_ERR_GRASP_BLOCKED = 524,   ///< position move stopped short of its target (in the way)

    /* 900-999: firmware bugs caught by an assert; gripper goes to its safe state */
    TFG_ERR_ASSERT = 900, ///< internal invariant violated
} tfg_err_t;

#endif
