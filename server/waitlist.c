/*
 * waitlist.c: parked connections (see waitlist.h).
 *
 * Invariants: an entry is in the list exactly while parked; it is
 * unlinked before its connection is resumed, so the owner may free it as
 * soon as the connection runs again; suspend and resume both happen under
 * mu, so a resume never precedes its suspend.
 */
#include <microhttpd.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "waitlist.h"

struct waitlist {
    pthread_mutex_t mu;
    struct waitlist_entry *head;
    uint64_t seq;
    int count;
};

int waitlist_create(struct waitlist **out)
{
    struct waitlist *w = calloc(1, sizeof(*w));

    *out = w;
    if (!w)
        return -1;
    pthread_mutex_init(&w->mu, NULL);
    return 0;
}

void waitlist_destroy(struct waitlist *w)
{
    if (!w)
        return;
    pthread_mutex_destroy(&w->mu);
    free(w);
}

uint64_t waitlist_seq(struct waitlist *w)
{
    uint64_t s;

    pthread_mutex_lock(&w->mu);
    s = w->seq;
    pthread_mutex_unlock(&w->mu);
    return s;
}

int waitlist_park(struct waitlist *w, struct waitlist_entry *e, uint64_t seq)
{
    int parked = 0;

    pthread_mutex_lock(&w->mu);
    if (w->seq == seq) {
        MHD_suspend_connection(e->conn);
        e->parked = 1;
        e->next = w->head;
        w->head = e;
        w->count++;
        parked = 1;
    }
    pthread_mutex_unlock(&w->mu);
    return parked;
}

/* Unlinks and resumes the entries for which pick() says so. mu held. */
static int wake_where(struct waitlist *w,
                      int (*pick)(const struct waitlist_entry *e,
                                  const void *arg),
                      const void *arg)
{
    struct waitlist_entry **pp = &w->head, *e;
    int n = 0;

    for (e = *pp; e; e = *pp) {
        if (!pick(e, arg)) {
            pp = &e->next;
            continue;
        }
        *pp = e->next;
        e->next = NULL;
        e->parked = 0;
        w->count--;
        n++;
        MHD_resume_connection(e->conn);
    }
    return n;
}

static int pick_key(const struct waitlist_entry *e, const void *arg)
{
    const char *key = arg;

    return !key || !*key || !e->key[0] || !strcmp(e->key, key);
}

static int pick_due(const struct waitlist_entry *e, const void *arg)
{
    return e->deadline_s <= *(const double *)arg;
}

void waitlist_wake(struct waitlist *w, const char *key)
{
    pthread_mutex_lock(&w->mu);
    w->seq++;
    wake_where(w, pick_key, key);
    pthread_mutex_unlock(&w->mu);
}

double waitlist_expire(struct waitlist *w, double now_s)
{
    struct waitlist_entry *e;
    double next = now_s + 3600.0;

    pthread_mutex_lock(&w->mu);
    wake_where(w, pick_due, &now_s);
    for (e = w->head; e; e = e->next)
        if (e->deadline_s < next)
            next = e->deadline_s;
    pthread_mutex_unlock(&w->mu);
    return next;
}

int waitlist_wake_all(struct waitlist *w)
{
    int n;

    pthread_mutex_lock(&w->mu);
    w->seq++;
    n = wake_where(w, pick_key, NULL);
    pthread_mutex_unlock(&w->mu);
    return n;
}

int waitlist_count(struct waitlist *w)
{
    int n;

    pthread_mutex_lock(&w->mu);
    n = w->count;
    pthread_mutex_unlock(&w->mu);
    return n;
}
