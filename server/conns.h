/*
 * conns.h: the open connections of the HTTP daemon and the deadlines of
 * the requests on them, against clients that send a request slowly to
 * hold a connection (slowloris).
 *
 * libmicrohttpd's idle timeout restarts with every byte received, so a
 * client that sends one header line every few seconds keeps its
 * connection for ever. Here every connection has a deadline by which the
 * next step must be done: the headers of its first request within
 * header_s of its opening; the body within body_s of the headers; the
 * headers of a next request on a kept-alive connection within idle_s of
 * the last answer. A request being handled (a parked claim, an event
 * stream) has none. conns_sweep(), called from the daemon's main thread,
 * ends the connections whose deadline passed: shutdown(2) of their
 * socket, which libmicrohttpd then sees as closed by the peer.
 *
 * Thread safety: conns_notify() and the conns_request_*() calls come from
 * libmicrohttpd's threads, conns_sweep() from another; the list is under
 * a mutex and a deadline is atomic. A socket is shut down only while its
 * connection is in the list, and libmicrohttpd closes it only after the
 * CLOSED notification took it out, so the number never names a socket
 * that was closed and reused.
 */
#ifndef SWASHGAP_CONNS_H
#define SWASHGAP_CONNS_H

#include <microhttpd.h>

struct conns;

/* Deadlines in seconds (header_s, body_s, idle_s > 0). NULL if out of
 * memory. */
struct conns *conns_create(double header_s, double body_s, double idle_s);

/* Frees c; every connection must have been closed. Accepts NULL. */
void conns_destroy(struct conns *c);

/* MHD_OPTION_NOTIFY_CONNECTION's callback (cls: the conns). */
void conns_notify(void *cls, struct MHD_Connection *mc, void **socket_context,
                  enum MHD_ConnectionNotificationCode code);

/* A request's headers are in: its body, if it has one (body 1), must
 * follow within body_s; without one, no deadline. */
void conns_request_started(struct conns *c, struct MHD_Connection *mc,
                           int body);

/* The request's body is in and its handler runs: no deadline. */
void conns_request_ready(struct conns *c, struct MHD_Connection *mc);

/* The request was answered: the next one's headers within idle_s. */
void conns_request_done(struct conns *c, struct MHD_Connection *mc);

/* Ends the connections past their deadline (at monotonic time now_s);
 * returns how many. */
int conns_sweep(struct conns *c, double now_s);

#endif
