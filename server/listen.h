/*
 * listen.h: the daemon's listening sockets (server/http.c hands them to
 * libmicrohttpd).
 */
#ifndef SWASHGAP_LISTEN_H
#define SWASHGAP_LISTEN_H

#include <stddef.h>
#include <sys/socket.h>

/* A listening TCP socket bound to sa (host and port only name it in the
 * message), or -1 with the reason in msg: a port in use is an error. */
int listen_tcp(const struct sockaddr *sa, socklen_t len, const char *host,
               int port, char *msg, size_t msz);

/* A listening Unix socket at path (mode 0600), or -1 with the reason in
 * msg; a stale socket file is replaced, a live daemon's is an error. */
int listen_unix(const char *path, char *msg, size_t msz);

#endif
