// SPDX-License-Identifier: Apache-2.0
// Sequence-number bookkeeping for one direction of the link: counts frames lost in gaps,
// recognises duplicates (a retransmitted command must not run twice) and late frames within a
// window, and follows a sender that restarted (SYNC flag, or a run of stale numbers).
#ifndef LINK_SEQ_H
#define LINK_SEQ_H

#include <stdbool.h>
#include <stdint.h>

#include "link/link_msgs.h"

#define LINK_SEQ_WINDOW                                                                            \
    LINK_FRAMING_SEQ_WINDOW ///< sequence numbers remembered behind the newest (count)
#define LINK_SEQ_RESYNC_AFTER                                                                      \
    LINK_FRAMING_SEQ_RESYNC_AFTER ///< stale frames in a row: a restart (count)

/// What to do with a frame, by its sequence number.
typedef enum {
    LINK_SEQ_NEW = 0,     ///< next or after a gap (the gap counted lost): accept
    LINK_SEQ_LATE = 1,    ///< behind the newest but not seen before (un-counts a loss): accept
    LINK_SEQ_RESTART = 2, ///< first frame, SYNC flag, or sender restart detected: accept
    LINK_SEQ_DUP = 3,     ///< seen already: drop (answer a command again, do not redo it)
    LINK_SEQ_STALE = 4,   ///< older than the window: drop
} link_seq_verdict_t;

/// Counters since init.
typedef struct {
    uint32_t accepted; ///< NEW + LATE + RESTART verdicts (count)
    uint32_t lost;     ///< sequence numbers skipped and not filled in later (count)
    uint32_t late;     ///< LATE verdicts (count)
    uint32_t dup;      ///< DUP verdicts (count)
    uint32_t stale;    ///< STALE verdicts (count)
    uint32_t restarts; ///< RESTART verdicts (count)
} link_seq_stats_t;

/// Tracker state.
typedef struct {
    bool started;        ///< a frame was accepted since init
    uint16_t last;       ///< newest accepted sequence number
    uint32_t seen;       ///< bit k: last - k was accepted
    uint8_t span;        ///< sequence numbers the window covers since the last restart (count)
    uint8_t stale_run;   ///< STALE verdicts in a row (count)
    link_seq_stats_t st; ///< counters
} link_seq_t;

/// Reset the tracker and its counters.
void link_seq_init(link_seq_t *s);

/// Classify the frame with sequence number seq and header flags (LINK_FLAG_SYNC restarts).
link_seq_verdict_t link_seq_check(link_seq_t *s, uint16_t seq, uint8_t flags);

/// True for the verdicts whose frame should be used (NEW, LATE, RESTART).
bool link_seq_accepts(link_seq_verdict_t v);

#endif
