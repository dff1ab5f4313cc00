/*
 * waitlist.h: HTTP connections parked until something changes.
 *
 * A worker's claim that finds the queue empty, and a server-sent event
 * stream that has nothing new, suspend their connection here instead of
 * holding one of the daemon's few threads. A change (a job queued, a job's
 * progress) wakes the entries waiting for it; a deadline wakes an entry
 * that waited long enough (the claim answers 204, the stream sends a
 * keep-alive). Woken connections are resumed, and libmicrohttpd calls
 * their handler or content reader again.
 *
 * Lost wake-ups are impossible: a waiter reads waitlist_seq() before it
 * looks for news, and waitlist_park() refuses to park it if a wake came
 * in between. Thread-safe; wake only after the change is committed.
 */
#ifndef SWASHGAP_WAITLIST_H
#define SWASHGAP_WAITLIST_H

#include <stdint.h>

struct MHD_Connection;

struct waitlist_entry {
    struct MHD_Connection *conn;
    char key[40];      /* what it waits for: a job id, or "" */
    double deadline_s; /* clock_mono_s() time to wake it anyway */
    struct waitlist_entry *next;
    int parked; /* linked and suspended */
};

struct waitlist;

/* Returns 0, or -1 if out of memory. */
int waitlist_create(struct waitlist **out);
/* Every entry must have been woken (waitlist_wake_all) first. */
void waitlist_destroy(struct waitlist *w);

/* The count of wakes so far; read it before looking for news. */
uint64_t waitlist_seq(struct waitlist *w);

/* Suspends e->conn and links e, unless a wake happened since seq was
 * read (then returns 0 and the caller looks again). Returns 1 if parked.
 * Call it only from the connection's handler or content reader. */
int waitlist_park(struct waitlist *w, struct waitlist_entry *e, uint64_t seq);

/* Wakes the entries waiting for key ("" or NULL: everyone). */
void waitlist_wake(struct waitlist *w, const char *key);

/* Wakes the entries whose deadline is at or before now_s; returns the
 * earliest deadline left (or now_s + 3600). */
double waitlist_expire(struct waitlist *w, double now_s);

/* Wakes everyone, for shutdown; returns how many were parked. */
int waitlist_wake_all(struct waitlist *w);

/* How many are parked now. */
int waitlist_count(struct waitlist *w);

#endif
