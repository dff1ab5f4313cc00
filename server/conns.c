/*
 * conns.c: connection deadlines against slow clients (see conns.h).
 *
 * Invariant: an entry is in the list from its connection's STARTED
 * notification to its CLOSED one; its deadline (monotonic milliseconds,
 * 0: none) is only ever written by the thread that serves the
 * connection, and read by the sweep.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <sys/socket.h>

#include "clock.h"
#include "conns.h"

struct conn_entry {
    struct conn_entry *prev, *next;
    MHD_socket fd;
    atomic_llong deadline_ms;
    int cut; /* shut down already */
};

struct conns {
    pthread_mutex_t mu;
    struct conn_entry *head;
    double header_s, body_s, idle_s;
};

static long long ms_after(double s)
{
    return (long long)(1e3 * (clock_mono_s() + s));
}

struct conns *conns_create(double header_s, double body_s, double idle_s)
{
    struct conns *c = calloc(1, sizeof(*c));

    if (!c)
        return NULL;
    pthread_mutex_init(&c->mu, NULL);
    c->header_s = header_s;
    c->body_s = body_s;
    c->idle_s = idle_s;
    return c;
}

void conns_destroy(struct conns *c)
{
    if (!c)
        return;
    pthread_mutex_destroy(&c->mu);
    free(c);
}

void conns_notify(void *cls, struct MHD_Connection *mc, void **socket_context,
                  enum MHD_ConnectionNotificationCode code)
{
    struct conns *c = cls;
    struct conn_entry *e = *socket_context;
    const union MHD_ConnectionInfo *i;

    if (code == MHD_CONNECTION_NOTIFY_STARTED) {
        e = calloc(1, sizeof(*e));
        *socket_context = e;
        if (!e)
            return; /* no deadline for this one: it is only a guard */
        i = MHD_get_connection_info(mc, MHD_CONNECTION_INFO_CONNECTION_FD);
        e->fd = i ? i->connect_fd : MHD_INVALID_SOCKET;
        atomic_store(&e->deadline_ms, ms_after(c->header_s));
        pthread_mutex_lock(&c->mu);
        e->next = c->head;
        if (c->head)
            c->head->prev = e;
        c->head = e;
        pthread_mutex_unlock(&c->mu);
        return;
    }
    if (!e)
        return;
    pthread_mutex_lock(&c->mu);
    if (e->prev)
        e->prev->next = e->next;
    else
        c->head = e->next;
    if (e->next)
        e->next->prev = e->prev;
    pthread_mutex_unlock(&c->mu);
    free(e);
    *socket_context = NULL;
}

static struct conn_entry *entry_of(struct MHD_Connection *mc)
{
    const union MHD_ConnectionInfo *i =
        MHD_get_connection_info(mc, MHD_CONNECTION_INFO_SOCKET_CONTEXT);

    return i ? i->socket_context : NULL;
}

static void set_deadline(struct MHD_Connection *mc, long long ms)
{
    struct conn_entry *e = entry_of(mc);

    if (e)
        atomic_store(&e->deadline_ms, ms);
}

void conns_request_started(struct conns *c, struct MHD_Connection *mc, int body)
{
    set_deadline(mc, body ? ms_after(c->body_s) : 0);
}

void conns_request_ready(struct conns *c, struct MHD_Connection *mc)
{
    (void)c;
    set_deadline(mc, 0);
}

void conns_request_done(struct conns *c, struct MHD_Connection *mc)
{
    set_deadline(mc, ms_after(c->idle_s));
}

int conns_sweep(struct conns *c, double now_s)
{
    long long now = (long long)(1e3 * now_s), d;
    struct conn_entry *e;
    int n = 0;

    pthread_mutex_lock(&c->mu);
    for (e = c->head; e; e = e->next) {
        d = atomic_load(&e->deadline_ms);
        if (d > 0 && d < now && !e->cut && e->fd != MHD_INVALID_SOCKET) {
            shutdown(e->fd, SHUT_RDWR);
            e->cut = 1;
            n++;
        }
    }
    pthread_mutex_unlock(&c->mu);
    return n;
}
