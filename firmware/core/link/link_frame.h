// SPDX-License-Identifier: Apache-2.0
// Host-link frames over a byte stream (USB CDC-ACM, UART, pty). On the wire a frame is
//   COBS( header | payload | CRC-32 ) 0x00
// header = u8 protocol version, u8 message ID, u8 flags, u16 sequence, u32 sender time (us), all
// little-endian; CRC-32 (IEEE, link_crc32.h) covers header and payload, stored little-endian.
// The streaming decoder takes one byte at a time, never reads a length from the wire, drops and
// counts every bad frame and starts over at the next 0x00, so a damaged frame costs only itself
// and, if its delimiter was hit, the frame after it.
#ifndef LINK_FRAME_H
#define LINK_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "link/link_cobs.h"
#include "link/link_msgs.h"
#include "tfg_err.h"

// The framing's numbers live in the link schema ([framing]), generated into link_msgs.h.
#define LINK_DELIM LINK_FRAMING_DELIM         ///< frame delimiter byte
#define LINK_HDR_LEN LINK_FRAMING_HEADER_LEN  ///< header bytes: version, ID, flags, seq, t_us
#define LINK_CRC_LEN LINK_FRAMING_CRC_LEN     ///< CRC-32 bytes after the payload
#define LINK_FLAG_SYNC LINK_FRAMING_FLAG_SYNC ///< flags bit 0: sequence numbering (re)starts

/// Shortest decoded frame: header and CRC, empty payload (bytes).
#define LINK_FRAME_MIN_RAW (LINK_HDR_LEN + LINK_CRC_LEN)
/// Longest decoded frame: header, LINK_MAX_PAYLOAD and CRC (bytes).
#define LINK_FRAME_MAX_RAW (LINK_HDR_LEN + LINK_MAX_PAYLOAD + LINK_CRC_LEN)
/// Longest frame on the wire for a payload of n bytes: COBS worst case plus delimiter (bytes).
#define LINK_FRAME_WIRE_MAX(n) (LINK_COBS_MAX_LEN(LINK_HDR_LEN + (n) + LINK_CRC_LEN) + 1u)
/// Longest frame on the wire (bytes).
#define LINK_FRAME_MAX_WIRE LINK_FRAME_WIRE_MAX(LINK_MAX_PAYLOAD)

/// Frame header, as decoded.
typedef struct {
    uint8_t version; ///< protocol version (LINK_PROTO_VERSION)
    uint8_t msg_id;  ///< LINK_MSG_*
    uint8_t flags;   ///< LINK_FLAG_* bits; unknown bits are ignored
    uint16_t seq;    ///< sender's frame counter, +1 per frame sent (wraps)
    uint32_t t_us;   ///< sender's clock when the content was produced (us, wraps)
} link_hdr_t;

/// A frame the decoder accepted.
typedef struct {
    link_hdr_t hdr;         ///< its header
    const uint8_t *payload; ///< its payload, inside the decoder: valid until the next push
    uint16_t n_payload;     ///< payload length (bytes)
    uint32_t crc;           ///< the frame's CRC-32 (as received, and checked)
} link_frame_t;

/// Encode one frame (COBS, trailing delimiter) into out; returns its length (bytes), or 0 if
/// n > LINK_MAX_PAYLOAD, cap < LINK_FRAME_WIRE_MAX(n) or a pointer is NULL.
size_t link_frame_encode(const link_hdr_t *hdr, const uint8_t *payload, size_t n, uint8_t *out,
                         size_t cap);

/// Result of pushing bytes into the decoder.
typedef enum {
    LINK_DEC_MORE = 0,  ///< consumed, no frame finished
    LINK_DEC_FRAME = 1, ///< *out holds an accepted frame
    LINK_DEC_ERROR = 2, ///< a frame was dropped and counted; *err says why
} link_dec_result_t;

/// Receive counters since init; every frame candidate ends in exactly one of them.
typedef struct {
    uint32_t bytes;         ///< bytes pushed (count)
    uint32_t frames;        ///< frames accepted (count)
    uint32_t err_cobs;      ///< dropped: COBS blocks broken (count)
    uint32_t err_crc;       ///< dropped: CRC mismatch (count)
    uint32_t err_too_long;  ///< dropped: longer than LINK_FRAME_MAX_RAW (count)
    uint32_t err_too_short; ///< dropped: shorter than LINK_FRAME_MIN_RAW (count)
    uint32_t err_version;   ///< dropped: other protocol version (count)
    uint32_t err_unknown;   ///< dropped: unknown ID or wrong direction (count)
    uint32_t err_length;    ///< dropped: payload length wrong for the message (count)
} link_rx_stats_t;

/// Streaming decoder: COBS is undone on the fly into buf, checks run at the delimiter.
typedef struct {
    uint8_t buf[LINK_FRAME_MAX_RAW]; ///< decoded bytes of the current frame
    uint16_t n;                      ///< bytes in buf
    uint8_t left;                    ///< data bytes still due in the current COBS block
    bool zero_pending;               ///< the block before this one ended with an implied 0x00
    bool empty_tail;                 ///< the current block is an empty one after an 0xFF block
    bool discarding;                 ///< frame overflowed buf: skip to the next delimiter
    bool started;                    ///< a non-delimiter byte arrived since the last delimiter
    uint8_t accept_dir;              ///< link_dir_t of the messages accepted
    link_rx_stats_t st;              ///< counters
} link_decoder_t;

/// Reset the decoder and its counters; accept: LINK_DIR_TO_DEVICE on the firmware.
void link_decoder_init(link_decoder_t *d, link_dir_t accept);

/// Push one byte. FRAME: *out is valid until the next push. ERROR: *err is TFG_ERR_LINK_COBS,
/// _CRC, _TOO_LONG, _TOO_SHORT, _VERSION, _UNKNOWN_MSG, _PAYLOAD_SHORT or _PAYLOAD_LONG.
link_dec_result_t link_decoder_push(link_decoder_t *d, uint8_t byte, link_frame_t *out,
                                    tfg_err_t *err);

/// Push bytes until a frame or an error comes out (or all n are used); *used = bytes consumed.
link_dec_result_t link_decoder_feed(link_decoder_t *d, const uint8_t *bytes, size_t n, size_t *used,
                                    link_frame_t *out, tfg_err_t *err);

/// Decoded bytes held for the frame in progress (bytes); 0 right after a delimiter.
size_t link_decoder_held(const link_decoder_t *d);

/// Frames dropped for any reason (count).
uint32_t link_rx_stats_dropped(const link_rx_stats_t *s);

#endif
