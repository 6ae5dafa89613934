/*
 * helper.h: what the parts of mqI share.  mqi.c speaks the request protocol on
 * stdin/stdout; frames.c turns messages into frames (hello, chunks, bye) and back and
 * watches the peer; a transport carries the frames: queue.c over two POSIX queues,
 * zmq.c over one ZeroMQ connection.  All state lives in one struct helper, passed to
 * every function.
 */
#ifndef MQI_HELPER_H
#define MQI_HELPER_H

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <mqueue.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#define HEADER 9                      /* type byte + 8-byte nonce */
#define MAX_MESSAGE (64L * 1024 * 1024) /* longest message accepted, bytes */
#define MAX_LINE 256                  /* longest request line */
#define MAX_WAIT_MS 1000000000000000LL /* longest RECEIVE or QUERY wait (31,000 years) */
#define TICK_MS 200                   /* how often a waiting helper checks its peer */
#define HEARTBEAT_MS 200              /* zmq: a frame at least this often while idle */
#define LOOK_MS 50                    /* how often a helper blocked on its queue looks at stdin */
#define SILENCE_MS 1000               /* zmq: a peer unheard for this long is gone */
#define WANT_MAXMSG 10                /* queue depth and message size: see PROTOCOL.md */
#define WANT_MSGSIZE 256

enum pending { IDLE, SENDING, RECEIVING, QUERYING };

struct buf {
	char *data;
	size_t len, cap;
};

struct peer {
	bool known, gone;
	unsigned char nonce[8];
	long pid;
	unsigned long long start;
	const char *gone_why;
	long long last_check;         /* when its liveness was last looked at, ms */
};

struct helper;

/* What a transport does; every function gets the helper. */
struct transport {
	void (*open)(struct helper *h);  /* sets in_size/out_size; exits 1 saying why */
	ssize_t (*recv)(struct helper *h, char *buf, size_t cap); /* -1, EAGAIN: none waits */
	int (*send)(struct helper *h, const char *buf, size_t len); /* -1, EAGAIN: full */
	/* wait for stdin, input (if in) or room (if out); sets the ready flags */
	int (*wait)(struct helper *h, bool in, bool out, int timeout_ms, bool ready[3]);
	/* wait up to timeout_ms for one frame, and nothing else (stdin is not watched);
	 * -1 with ETIMEDOUT when none came.  NULL for a transport that cannot. */
	ssize_t (*recv_wait)(struct helper *h, char *buf, size_t cap, int timeout_ms);
	bool (*peer_alive)(struct helper *h);  /* looked at once a tick */
	bool (*hello_ok)(struct helper *h, long pid, unsigned long long start);
	void (*close)(struct helper *h);  /* after the bye: let go, unlink what is ours */
	bool heartbeats;                  /* send a frame at least every HEARTBEAT_MS */
};

struct helper {
	const struct transport *t;
	mqd_t out, in;
	mqd_t in_wait;                /* the same queue as in, opened to block: -1 if not */
	char out_name[NAME_MAX], in_name[NAME_MAX];
	long in_size, out_size;       /* message sizes of the two queues */
	unsigned char nonce[8];
	char *frame;                  /* one queue message, msgsize bytes */
	bool have_proc;
	struct peer peer;

	struct buf asm_;              /* chunks of the message being re-joined */
	bool asm_dropping;            /* inside a message too long to keep, until its end */
	struct buf hand;              /* one whole message received, not yet delivered */
	bool hand_ready;

	struct buf in_req;            /* bytes read from stdin, not yet parsed */
	bool stdin_eof;
	size_t skip;                  /* bytes of a refused SEND still to be discarded */
	bool skip_line;               /* discarding an over-long request line to its end */
	struct buf reply;             /* a MSG frame being written */

	enum pending pending;
	bool hello_pending;
	long long last_sent, last_heard; /* ms: the heartbeats of the zmq transport */

	/* zmq: -l (bind) or -c (connect) ENDPOINT, -k KEYFILE; the socket and its peer */
	const char *endpoint, *keyfile;
	bool listen, bound;
	void *zctx, *zsock, *zmon;    /* zmon: the socket's handshake failures */
	unsigned char route[256], peer_route[256]; /* the sender of the frame being taken */
	size_t route_len, peer_route_len;
	struct buf out_msg;           /* the message a SEND is putting on the queue */
	size_t out_off;
	long long deadline_ms;        /* end of a RECEIVE's or QUERY's wait; -1 = none */
};


/* mqi.c */
long long now_ms(void);
bool buf_reserve(struct buf *b, size_t extra);
void buf_drop(struct buf *b, size_t n);
void reply(struct helper *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
_Noreturn void cleanup_and_exit(struct helper *h, int status);

/* frames.c */
void frames_set_up(struct helper *h);
void frames_close(struct helper *h);
void check_peer(struct helper *h);
void take_incoming(struct helper *h, const char *m, size_t len); /* one frame, taken */
void drain_incoming(struct helper *h);
void pump_outgoing(struct helper *h);
unsigned long long process_start(long pid);

/* queue.c, zmq.c */
extern const struct transport queue_transport;
extern const struct transport *const zmq_transport; /* NULL when built without ZeroMQ */
int zmq_make_keyfile(const char *path);
#define NO_ZMQ "this mqI was built without ZeroMQ (install libzmq3-dev, then reinstall snarpy)"

#endif
