/*
 * listen.c: the daemon's listening sockets, made here rather than by
 * libmicrohttpd so that each failure says what it was (see listen.h).
 */
#include <errno.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "listen.h"

/* A listening TCP socket on sa, made here rather than by libmicrohttpd
 * so that a busy port is an error that says so. SO_REUSEADDR only lets
 * it bind over connections in TIME_WAIT; no SO_REUSEPORT, which would let
 * a second daemon share the port (and the kernel split the clients
 * between two databases). */
int listen_tcp(const struct sockaddr *sa, socklen_t len, const char *host,
               int port, char *msg, size_t msz)
{
    int fd = socket(sa->sa_family, SOCK_STREAM | SOCK_CLOEXEC, 0), one = 1;

    if (fd < 0) {
        snprintf(msg, msz, "cannot make a socket: %s", strerror(errno));
        return -1;
    }
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0 ||
        (sa->sa_family == AF_INET6 &&
         setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof(one)) != 0)) {
        snprintf(msg, msz, "cannot set up the socket: %s", strerror(errno));
        close(fd);
        return -1;
    }
    if (bind(fd, sa, len) != 0) {
        int e = errno;

        if (e == EADDRINUSE)
            snprintf(msg, msz,
                     "port %d on %s is in use (by another swashgap serve, or "
                     "another program); choose another with --port",
                     port, host);
        else
            snprintf(msg, msz, "cannot listen on %s port %d: %s", host, port,
                     strerror(e));
        close(fd);
        return -1;
    }
    if (listen(fd, 1024) != 0) {
        snprintf(msg, msz, "cannot listen on %s port %d: %s", host, port,
                 strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

/* A listening Unix socket at path, for the local workers and health
 * checks: a reserve that a flood of TCP connections cannot take. A stale
 * socket file is replaced; one that a live daemon answers on is an
 * error. Only the owner may connect (mode 0600). */
int listen_unix(const char *path, char *msg, size_t msz)
{
    struct sockaddr_un sa;
    struct stat st;
    int fd;

    memset(&sa, 0, sizeof(sa));
    sa.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof(sa.sun_path)) {
        snprintf(msg, msz, "the socket path %s is longer than %zu bytes", path,
                 sizeof(sa.sun_path) - 1);
        return -1;
    }
    memcpy(sa.sun_path, path, strlen(path) + 1);
    fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        snprintf(msg, msz, "cannot make a socket: %s", strerror(errno));
        return -1;
    }
    if (lstat(path, &st) == 0 && S_ISSOCK(st.st_mode)) {
        if (connect(fd, (struct sockaddr *)&sa, sizeof(sa)) == 0) {
            snprintf(msg, msz, "%s is in use by another daemon", path);
            close(fd);
            return -1;
        }
        close(fd);
        unlink(path);
        fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (fd < 0) {
            snprintf(msg, msz, "cannot make a socket: %s", strerror(errno));
            return -1;
        }
    }
    if (bind(fd, (struct sockaddr *)&sa, sizeof(sa)) != 0 ||
        chmod(path, 0600) != 0 || listen(fd, 256) != 0) {
        snprintf(msg, msz, "cannot listen on %s: %s", path, strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}
