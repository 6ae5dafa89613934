/*
 * zmq.c: the ZeroMQ transport (mqi -t zmq), for a lower brain on another machine.
 *
 * One connection carries both directions: the side that listens (-l, the lower brain)
 * has a ROUTER socket, the side that connects (-c) a DEALER.  PROTOCOL.md says why: a
 * DEALER reconnects by itself (PAIR does not over TCP), one endpoint serves both
 * directions (PUSH/PULL would need two), and the ROUTER sends only to the peer whose
 * hello it accepted, so a second client that connects cannot take messages meant for
 * the first.  The high-water marks are the queue depth, so SEND waits as it does on a
 * full queue.  A peer is gone when nothing was heard from it for SILENCE_MS while
 * nothing of its waits unread: each side sends a heartbeat (P) when idle.
 */
#include "helper.h"

#ifdef HAVE_ZMQ
#include <zmq.h>

#define ZMQ_FRAME 8192 /* the largest frame on a zmq link; longer messages are split */
#define LINGER_MS 500  /* how long closing may take to get the bye out */
#define MONITOR "inproc://mqi-handshakes"
#define KEY_MISMATCH "the handshake with the other side failed: the two sides have " \
	"different keys (-k), or only one of them has a key"

/* Read and drop the rest of a multi-part message. */
static void skip_parts_of(void *socket)
{
	int more = 0;
	size_t len = sizeof more;
	while (zmq_getsockopt(socket, ZMQ_RCVMORE, &more, &len) == 0 && more) {
		char junk[64];
		zmq_recv(socket, junk, sizeof junk, ZMQ_DONTWAIT);
	}
}

static _Noreturn void zfail(struct helper *h, const char *what)
{
	const char *why = zmq_strerror(zmq_errno());
	fprintf(stderr, "mqi: %s %s: %s\n", what, h->endpoint, why);
	reply(h, "ERR %s %s: %s", what, h->endpoint, why);
	cleanup_and_exit(h, 1);
}

static void set_int(struct helper *h, int option, int value)
{
	if (zmq_setsockopt(h->zsock, option, &value, sizeof value) < 0)
		zfail(h, "cannot set up a socket for");
}

/* Whether only this machine can reach the endpoint. */
static bool local_only(const char *endpoint)
{
	static const char *const local[] = {"ipc://", "inproc://", "tcp://127.", "tcp://localhost:",
					    "tcp://[::1]:"};
	for (size_t i = 0; i < sizeof local / sizeof *local; i++)
		if (strncmp(endpoint, local[i], strlen(local[i])) == 0)
			return true;
	return false;
}

/* -k KEYFILE: four Z85 keys, one a line: the listening side's public and secret key,
 * then the connecting side's.  Both sides read the same file, so it is the run's shared
 * secret: without it nobody completes CURVE's handshake with the listening side. */
static void zmq_curve(struct helper *h)
{
	char keys[4][48];
	int n = 0;
	FILE *f = fopen(h->keyfile, "r");
	while (f && n < 4 && fscanf(f, "%47s", keys[n]) == 1 && strlen(keys[n]) == 40)
		n++;
	if (f)
		fclose(f);
	if (n != 4) {
		fprintf(stderr, "mqi: %s is not a key file of four Z85 keys (mqi -K FILE makes one)\n",
			h->keyfile);
		reply(h, "ERR %s is not a key file of four Z85 keys", h->keyfile);
		cleanup_and_exit(h, 1);
	}
	int ok = h->listen
		? zmq_setsockopt(h->zsock, ZMQ_CURVE_SECRETKEY, keys[1], 40)
		: zmq_setsockopt(h->zsock, ZMQ_CURVE_SERVERKEY, keys[0], 40) |
		  zmq_setsockopt(h->zsock, ZMQ_CURVE_PUBLICKEY, keys[2], 40) |
		  zmq_setsockopt(h->zsock, ZMQ_CURVE_SECRETKEY, keys[3], 40);
	if (h->listen)
		set_int(h, ZMQ_CURVE_SERVER, 1);
	if (ok != 0)
		zfail(h, "cannot use the keys (is this libzmq built with CURVE?) for");
}

/* mqi -K FILE: write a new key file, mode 0600; the exit status. */
int zmq_make_keyfile(const char *path)
{
	char keys[4][41];
	if (zmq_curve_keypair(keys[0], keys[1]) || zmq_curve_keypair(keys[2], keys[3])) {
		fprintf(stderr, "mqi: this libzmq cannot make CURVE keys: %s\n", zmq_strerror(errno));
		return 1;
	}
	int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0600);
	FILE *f = fd < 0 ? NULL : fdopen(fd, "w");
	if (!f) {
		fprintf(stderr, "mqi: cannot make key file %s: %s\n", path, strerror(errno));
		return 1;
	}
	fprintf(f, "%s\n%s\n%s\n%s\n", keys[0], keys[1], keys[2], keys[3]);
	return fclose(f) == 0 ? 0 : 1;
}

/* A failed handshake is the only sign ZeroMQ gives of a key that does not match (the
 * other side drops the connection and the connector retries for ever), so the socket's
 * monitor reports those events to us. */
static void zmq_watch_handshakes(struct helper *h)
{
	int events = ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
		     ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;
	if (zmq_socket_monitor(h->zsock, MONITOR, events) < 0 ||
	    !(h->zmon = zmq_socket(h->zctx, ZMQ_PAIR)) || zmq_connect(h->zmon, MONITOR) < 0)
		zfail(h, "cannot watch the handshakes of");
}

/* Before any peer was accepted, a failed handshake ends the wait for one: the keys do
 * not match, and waiting longer cannot mend that.  Once a run is on, another client's
 * failed handshake is none of its business. */
static void zmq_take_handshake_events(struct helper *h)
{
	char event[6];
	while (zmq_recv(h->zmon, event, sizeof event, ZMQ_DONTWAIT) >= 0) {
		skip_parts_of(h->zmon); /* the endpoint's address */
		if (!h->peer.known) {
			h->peer.known = h->peer.gone = true;
			h->peer.gone_why = KEY_MISMATCH;
		}
	}
}

static void zmq_open(struct helper *h)
{
	h->zctx = zmq_ctx_new();
	h->zsock = h->zctx ? zmq_socket(h->zctx, h->listen ? ZMQ_ROUTER : ZMQ_DEALER) : NULL;
	if (!h->zsock)
		zfail(h, "cannot make a socket for");
	set_int(h, ZMQ_SNDHWM, WANT_MAXMSG);
	set_int(h, ZMQ_RCVHWM, WANT_MAXMSG);
	set_int(h, ZMQ_LINGER, LINGER_MS);
	if (h->listen) {
		set_int(h, ZMQ_ROUTER_MANDATORY, 1); /* a full or absent peer is EAGAIN, not a drop */
		set_int(h, ZMQ_ROUTER_HANDOVER, 1);  /* our peer reconnecting keeps its place */
	} else {
		unsigned char id[9] = {'S'};         /* the same id after a reconnect */
		memcpy(id + 1, h->nonce, 8);
		if (zmq_setsockopt(h->zsock, ZMQ_ROUTING_ID, id, sizeof id) < 0)
			zfail(h, "cannot set up a socket for");
	}
	if (h->keyfile)
		zmq_curve(h);
	zmq_watch_handshakes(h);
	umask(077); /* an ipc:// socket file only this user may connect to */
	if (h->listen ? zmq_bind(h->zsock, h->endpoint) : zmq_connect(h->zsock, h->endpoint))
		zfail(h, h->listen ? "cannot listen on" : "cannot connect to");
	h->bound = h->listen;
	if (h->listen && !local_only(h->endpoint) && !h->keyfile)
		fprintf(stderr, "mqi: listening on %s without -k KEYFILE: anyone who can reach it "
			"can drive the robot\n", h->endpoint);
	h->in_size = h->out_size = ZMQ_FRAME;
}


static ssize_t zmq_recv_frame(struct helper *h, char *buf, size_t cap)
{
	for (;;) {
		if (h->listen) { /* a ROUTER gives the sender's routing id first */
			int r = zmq_recv(h->zsock, h->route, sizeof h->route, ZMQ_DONTWAIT);
			if (r < 0)
				return -1;
			h->route_len = (size_t)r < sizeof h->route ? (size_t)r : sizeof h->route;
		}
		int n = zmq_recv(h->zsock, buf, cap, ZMQ_DONTWAIT);
		if (n < 0 && !h->listen)
			return -1;
		skip_parts_of(h->zsock);
		if (n >= 0 && (size_t)n <= cap)
			return n;
		/* a frame larger than any we send, or a routing id alone: not ours, dropped */
	}
}

static int zmq_send_frame(struct helper *h, const char *buf, size_t len)
{
	if (h->listen) {
		if (!h->peer.known) { /* nobody to send to until a hello came */
			errno = EAGAIN;
			return -1;
		}
		if (zmq_send(h->zsock, h->peer_route, h->peer_route_len, ZMQ_DONTWAIT | ZMQ_SNDMORE) < 0) {
			if (errno == EHOSTUNREACH) /* disconnected: it may come back, or fall silent */
				errno = EAGAIN;
			return -1;
		}
	}
	return zmq_send(h->zsock, buf, len, ZMQ_DONTWAIT) < 0 ? -1 : 0;
}

static int zmq_wait(struct helper *h, bool in, bool out, int timeout_ms, bool ready[3])
{
	/* A ROUTER always looks writable, so a listening side waiting to send looks again
	 * every few milliseconds instead. */
	bool poll_out = out && !h->listen;
	if (out && h->listen && (timeout_ms < 0 || timeout_ms > 5))
		timeout_ms = 5;
	zmq_pollitem_t items[3] = {
		{.socket = NULL, .fd = STDIN_FILENO, .events = h->stdin_eof ? 0 : ZMQ_POLLIN},
		{.socket = h->zsock, .events = (short)((in ? ZMQ_POLLIN : 0) |
						       (poll_out ? ZMQ_POLLOUT : 0))},
		{.socket = h->zmon, .events = ZMQ_POLLIN},
	};
	int n = zmq_poll(items, 3, timeout_ms);
	if (n > 0 && (items[2].revents & ZMQ_POLLIN))
		zmq_take_handshake_events(h);
	ready[0] = n > 0 && (items[0].revents & (ZMQ_POLLIN | ZMQ_POLLERR));
	ready[1] = n > 0 && (items[1].revents & ZMQ_POLLIN);
	ready[2] = out && (!poll_out || (n > 0 && (items[1].revents & ZMQ_POLLOUT)));
	return n;
}

/* Alive while heard from lately, or while its frames wait unread (we are not listening). */
static bool zmq_peer_alive(struct helper *h)
{
	if (now_ms() - h->last_heard < SILENCE_MS)
		return true;
	int events = 0;
	size_t len = sizeof events;
	return zmq_getsockopt(h->zsock, ZMQ_EVENTS, &events, &len) == 0 && (events & ZMQ_POLLIN);
}

/* Across machines a pid says nothing: the nonce and the heartbeats stand for it.  A
 * listening side talks to one peer; another client's hello counts only once it is gone. */
static bool zmq_hello_ok(struct helper *h, long pid, unsigned long long start)
{
	(void)pid;
	(void)start;
	if (!h->listen)
		return true;
	bool same = h->route_len == h->peer_route_len &&
		    memcmp(h->route, h->peer_route, h->route_len) == 0;
	if (h->peer.known && !h->peer.gone && !same)
		return false;
	memcpy(h->peer_route, h->route, h->route_len);
	h->peer_route_len = h->route_len;
	return true;
}

static void zmq_close_all(struct helper *h)
{
	if (h->zsock && h->listen && h->bound) {
		zmq_unbind(h->zsock, h->endpoint);
		if (strncmp(h->endpoint, "ipc://", 6) == 0 && h->endpoint[6] != '@')
			unlink(h->endpoint + 6); /* the socket file this helper made */
	}
	if (h->zmon)
		zmq_close(h->zmon);
	if (h->zsock)
		zmq_close(h->zsock);
	if (h->zctx)
		zmq_ctx_term(h->zctx);
}

static const struct transport zmq_ops = {
	.open = zmq_open,
	.recv = zmq_recv_frame,
	.send = zmq_send_frame,
	.wait = zmq_wait,
	.peer_alive = zmq_peer_alive,
	.hello_ok = zmq_hello_ok,
	.close = zmq_close_all,
	.heartbeats = true,
};
const struct transport *const zmq_transport = &zmq_ops;
#else
const struct transport *const zmq_transport = NULL;

int zmq_make_keyfile(const char *path)
{
	fprintf(stderr, "mqi: cannot make %s: " NO_ZMQ "\n", path);
	return 2;
}
#endif
